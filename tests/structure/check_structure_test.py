"""Tests tests/structure/check_structure.py on small trees made for each case: a forbidden include
is found and an allowed one is not, lengths are counted as a person would (braces in strings,
comments and raw strings do not count; a lambda belongs to its function), and a source without a
test is named."""
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import check_structure  # noqa: E402

TABLE = """# x
| room | may include |
|---|---|
| `sim/` | nothing else |
| `render/` | `sim/` |
| `server/base/` | `sim/` |
| `server/spool/` | `server/base/`, `sim/` |
| `server/cli/` | `server/spool/`, `server/base/`, `sim/`, `render/` |

after the table
"""


def tree(tmp_path, files):
    (tmp_path / "ARCHITECTURE.md").write_text(TABLE)
    for name, text in files.items():
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return tmp_path


def test_room_table_is_read_from_architecture(tmp_path):
    table = check_structure.room_table(tree(tmp_path, {}))
    assert table["sim"] == set()
    assert table["server/spool"] == {"server/base", "sim"}
    assert set(table) == {"sim", "render", "server/base", "server/spool", "server/cli"}


def test_forbidden_include_is_a_breach_and_allowed_ones_are_not(tmp_path):
    root = tree(tmp_path, {
        "server/spool/spool.h": '#include "server/base/a.h"\n#include "sim/model.h"\n'
                                '#include <vector>\n#include "server/spool/other.h"\n',
        "server/spool/bad.cc": '// x\n#include "server/cli/cli.h"\n',
        "sim/model.h": '#include "render/scene.h"\n',
        "render/scene.h": '#include "sim/model.h"\n',
    })
    breaches = check_structure.check_rooms(root)
    assert len(breaches) == 2, breaches
    assert breaches[0].startswith("render/") is False
    assert any(b.startswith("server/spool/bad.cc:2: includes server/cli/cli.h") for b in breaches)
    assert any(b.startswith("sim/model.h:1: includes render/scene.h") for b in breaches)


def test_a_room_missing_from_the_table_is_a_breach(tmp_path):
    root = tree(tmp_path, {"server/daemon/daemon.cc": "int x;\n"})
    assert check_structure.check_rooms(root) == [
        "server/daemon/daemon.cc: room 'server/daemon' is not in ARCHITECTURE.md's room table"]


def function_of(lines, name="f"):
    body = "\n".join(f"  x += {i};" for i in range(lines - 2))
    return f"int {name}(int x) {{\n{body}\n}}\n"


def test_function_lengths_count_from_signature_to_closing_brace(tmp_path):
    text = ("namespace a {\nnamespace {\n" + function_of(120, "ok") + "}\n" +
            "struct S {\n  int g() const { return 1; }\n};\n" + function_of(121, "long_one") +
            "}  // namespace a\n")
    found = {name: count for name, _, count in check_structure.functions(text)}
    assert found == {"ok": 120, "g": 1, "long_one": 121}
    root = tree(tmp_path, {"sim/x.cc": text})
    breaches = check_structure.check_lengths(root)
    assert breaches == ["sim/x.cc:127: long_one is 121 lines (at most 120)"]


def test_braces_in_strings_comments_and_lambdas_do_not_split_a_function():
    text = ('void f() {\n'
            '  const char* s = "}}}";  // }\n'
            '  /* { */ auto l = [] { return 0; };\n'
            "  char c = '}';\n"
            "  long big = 1'000'000'000;\n"
            '  const char* r = R"x(} { })x";\n'
            '  if (l()) { return; }\n'
            '}\n'
            'void g() {}\n')
    assert [(n, c) for n, _, c in check_structure.functions(text)] == [("f", 8), ("g", 1)]


def test_file_over_700_lines_is_a_breach(tmp_path):
    root = tree(tmp_path, {"render/big.cc": "int x;\n" * 701, "render/fits.cc": "int y;\n" * 700})
    assert check_structure.check_lengths(root) == ["render/big.cc: 701 lines (at most 700)"]


def test_every_source_has_a_test_or_a_cover(tmp_path):
    root = tree(tmp_path, {
        "sim/a.cc": "", "sim/b.cc": "", "sim/c.cc": "", "sim/c.h": "",
        "tests/sim/a_test.cc": "",
        "tests/COVERAGE.md": "- `sim/b.cc`: tests/sim/a_test.cc\n- `sim/gone.cc`: x\n",
    })
    assert check_structure.check_tests(root) == [
        "sim/c.cc: no tests/sim/c_test.cc and no line in tests/COVERAGE.md",
        "tests/COVERAGE.md names sim/gone.cc, which does not exist",
    ]


def test_the_repository_obeys_its_own_walls():
    root = pathlib.Path(__file__).resolve().parents[2]
    assert check_structure.check_rooms(root) == []
