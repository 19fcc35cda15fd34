#!/usr/bin/env python3
"""Checks the include rule between drive/'s subfolders (see drive/CMakeLists.txt): a file
in drive/<sub>/ may include drive/<sub>/ and the subfolders listed before <sub>, never one
listed after it, so the dependencies between the subfolders stay one-way and acyclic.
Also checks that only drive/world/world.cpp and signals.cpp include libsumo. Usage: check_drive_includes.py
SOURCE_DIR; prints every violation and exits 1 when there is one."""
import pathlib
import re
import sys

ORDER = ["world", "camera", "drivers", "episodes", "dagger", "suites"]
# Subfolders that may not include each other although one is listed after the other.
FORBIDDEN = {("suites", "dagger")}
# The only files that call libsumo (the World, and its link and foe queries).
LIBSUMO_USERS = {"world/world.cpp", "world/signals.cpp"}
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^">]+)[">]')


def main(root: pathlib.Path) -> int:
    problems = []
    drive = root / "drive"
    for path in sorted(drive.rglob("*")):
        if path.suffix not in (".h", ".cpp"):
            continue
        rel = path.relative_to(drive)
        if len(rel.parts) < 2 or rel.parts[0] not in ORDER:
            problems.append(f"{path}: drive/ sources live in one of {', '.join(ORDER)}")
            continue
        sub = rel.parts[0]
        for n, line in enumerate(path.read_text().splitlines(), 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            target = m.group(1)
            if target.startswith("libsumo/") and rel.as_posix() not in LIBSUMO_USERS:
                problems.append(f"{path}:{n}: only {', '.join(sorted(LIBSUMO_USERS))} include libsumo")
            parts = target.split("/")
            if parts[0] != "drive" or len(parts) < 3 or parts[1] not in ORDER:
                continue
            other = parts[1]
            if ORDER.index(other) > ORDER.index(sub) or (sub, other) in FORBIDDEN:
                problems.append(f"{path}:{n}: drive/{sub}/ must not include {target}")
    for p in problems:
        print(p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")))
