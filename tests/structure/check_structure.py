#!/usr/bin/env python3
"""The house's walls, checked from the source text (run by ctest, so by the README's test command).

  check_structure.py rooms   [ROOT]  every #include of sim/, render/, server/, python/ against the
                                     room table in ARCHITECTURE.md (a forbidden include fails)
  check_structure.py lengths [ROOT]  no source file over 700 lines, no function over 120 lines;
                                     --list N prints every function longer than N lines
  check_structure.py tests   [ROOT]  the sources without a same-name test, and what covers them

Exit 0 when the tree obeys, 1 with one line per breach otherwise.
"""
import pathlib
import re
import sys

SOURCE_ROOTS = ("sim", "render", "server", "python")
MAX_FILE_LINES = 700
MAX_FUNCTION_LINES = 120


def sources(root):
    for top in SOURCE_ROOTS:
        for path in sorted((root / top).rglob("*")):
            if path.suffix in (".h", ".cc") and path.is_file():
                yield path


def room_of(relative):
    """The room a project path belongs to: sim, render, or server/<room>."""
    parts = pathlib.PurePosixPath(relative).parts
    if parts[0] == "server" and len(parts) > 2:
        return "server/" + parts[1]
    return parts[0]


def room_table(root):
    """ARCHITECTURE.md's table `| room | may include |`: {room: set of rooms}."""
    text = (root / "ARCHITECTURE.md").read_text()
    table = {}
    in_table = False
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")] if line.startswith("|") else []
        if len(cells) >= 2 and cells[0] == "room" and cells[1].startswith("may include"):
            in_table = True
            continue
        if not in_table:
            continue
        if not cells:
            break
        if set(cells[0]) <= set("-: "):
            continue
        room = cells[0].strip("`").rstrip("/")
        allowed = {m.rstrip("/") for m in re.findall(r"`([a-z/]+)`", cells[1])}
        table[room] = allowed
    if not table:
        sys.exit("check_structure: ARCHITECTURE.md has no '| room | may include |' table")
    return table


INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')


def check_rooms(root):
    table = room_table(root)
    breaches = []
    for path in sources(root):
        relative = path.relative_to(root).as_posix()
        room = room_of(relative)
        if room not in table:
            breaches.append(f"{relative}: room '{room}' is not in ARCHITECTURE.md's room table")
            continue
        for number, line in enumerate(path.read_text().splitlines(), 1):
            match = INCLUDE.match(line)
            if not match:
                continue
            target = match.group(1)
            if target.split("/")[0] not in SOURCE_ROOTS:
                continue  # a header beside the file or a third-party one
            target_room = room_of(target)
            if target_room != room and target_room not in table[room]:
                allowed = ", ".join(sorted(table[room])) or "nothing else"
                breaches.append(f"{relative}:{number}: includes {target} ({target_room}); "
                                f"{room} may include {allowed}")
    return breaches


def strip_code(text):
    """The text with comments, strings and character literals blanked (newlines kept)."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("\n" * text.count("\n", i, j))
            i = j
        elif text.startswith('R"', i) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            open_paren = text.find("(", i)
            delimiter = text[i + 2:open_paren]
            j = text.find(")" + delimiter + '"', open_paren)
            j = n if j < 0 else j + len(delimiter) + 2
            out.append('""' + "\n" * text.count("\n", i, j))
            i = j
        elif c == "'" and i > 0 and text[i - 1].isalnum() and i + 1 < n and text[i + 1].isalnum():
            out.append(c)  # a digit separator (1'000'000), not a character literal
            i += 1
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(c + c)
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


HEAD_IS_SCOPE = re.compile(r"\b(namespace|class|struct|union|enum)\b[^;()]*$")


def functions(text):
    """(name, first line, line count) of every function body at namespace or class scope."""
    code = strip_code(text)
    found = []
    stack = []  # for each open brace: (kind, start line, head)
    head_start = 0
    line = 1
    for i, c in enumerate(code):
        if c == "\n":
            line += 1
        elif c == "{":
            head = code[head_start:i]
            enclosing_is_scope = all(kind == "scope" for kind, _, _ in stack)
            if not enclosing_is_scope:
                kind = "inner"
            elif HEAD_IS_SCOPE.search(head.split(";")[-1]) or head.strip().endswith("="):
                kind = "scope"
            elif ")" in head:
                kind = "function"
            else:
                kind = "scope" if head.strip().endswith(("extern \"\"",)) else "inner"
            stack.append((kind, line, head))
            head_start = i + 1
        elif c == "}":
            if stack:
                kind, start, head = stack.pop()
                if kind == "function":
                    name = re.findall(r"([~\w:]+)\s*\(", head)
                    found.append((name[0] if name else "?", start, line - start + 1))
            head_start = i + 1
        elif c == ";" and all(kind == "scope" for kind, _, _ in stack):
            head_start = i + 1
    return found


def check_lengths(root, list_over=None):
    breaches = []
    listing = []
    for path in sources(root):
        relative = path.relative_to(root).as_posix()
        text = path.read_text()
        lines = text.count("\n")
        if lines > MAX_FILE_LINES:
            breaches.append(f"{relative}: {lines} lines (at most {MAX_FILE_LINES})")
        for name, start, count in functions(text):
            if count > MAX_FUNCTION_LINES:
                breaches.append(f"{relative}:{start}: {name} is {count} lines "
                                f"(at most {MAX_FUNCTION_LINES})")
            if list_over is not None and count > list_over:
                listing.append((count, f"{relative}:{start}: {name}"))
    for count, where in sorted(listing, reverse=True):
        print(f"{count:5d} {where}")
    return breaches


def check_tests(root):
    """Every .cc source's same-name test under tests/, or the line of tests/COVERAGE.md naming
    the test that covers it; a source in neither is a breach."""
    covered = {}
    coverage = root / "tests" / "COVERAGE.md"
    if coverage.exists():
        for line in coverage.read_text().splitlines():
            match = re.match(r"^- `([^`]+)`: (.+)$", line)
            if match:
                covered[match.group(1)] = match.group(2)
    breaches = []
    for path in sources(root):
        if path.suffix != ".cc":
            continue
        relative = path.relative_to(root).as_posix()
        test = root / "tests" / pathlib.PurePosixPath(relative).with_name(path.stem + "_test.cc")
        if test.exists():
            continue
        if relative in covered:
            continue
        breaches.append(f"{relative}: no {test.relative_to(root)} and no line in tests/COVERAGE.md")
    for source in covered:
        if not (root / source).exists():
            breaches.append(f"tests/COVERAGE.md names {source}, which does not exist")
    return breaches


def main(argv):
    if len(argv) < 2 or argv[1] not in ("rooms", "lengths", "tests"):
        sys.exit(__doc__)
    args = argv[2:]
    list_over = None
    if "--list" in args:
        k = args.index("--list")
        list_over = int(args[k + 1])
        del args[k:k + 2]
    root = pathlib.Path(args[0] if args else pathlib.Path(__file__).resolve().parents[2])
    if argv[1] == "rooms":
        breaches = check_rooms(root)
    elif argv[1] == "lengths":
        breaches = check_lengths(root, list_over)
    else:
        breaches = check_tests(root)
    for breach in breaches:
        print(breach)
    print(f"check_structure {argv[1]}: {len(breaches)} breaches")
    return 1 if breaches else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
