// What one frame of the scene shows besides its geometry: the camera looking at the state
// (state_at and the deflection scale are declared in render/scene.h).
#pragma once

#include <Eigen/Dense>

#include "render/scene.h"
#include "render/video_spec.h"

namespace boomsim::render {

// The spec's camera at the frame `f` of a scene inside `scene_bounds` (centred at `scene_centre`):
// the side and three-quarter views fit the whole scene, the follow camera aims at the platform as
// drawn.
Camera scene_camera(const VideoSpec& spec, const Eigen::AlignedBox3f& scene_bounds,
                    const Eigen::Vector3f& scene_centre, const FrameState& f);

}  // namespace boomsim::render
