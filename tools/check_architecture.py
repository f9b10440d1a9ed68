#!/usr/bin/env python3
"""Checks the house against its plan (docs/design.md, the table between the `architecture`
markers) and the build (the CMakeLists.txt under src/):

- every library in the table exists in CMake with exactly the table's dependencies on our other
  libraries, and each depends only on libraries above it in the table (dependencies point down);
- every #include of a file under src/ or include/ names a header of its own library or of a
  declared dependency; quoted includes are either "metricsfm/..." or a private header in the
  including file's own folder (never "../", never another folder's private header), or a file
  the build generates from one of that folder's sources (X_js.inc from X.js);
- third-party headers appear only in the folders the table allows (PCL in geometry, segment and
  io's PCD reader, Ceres in refine, ...); public headers under include/metricsfm/ (but internal/)
  include only the standard library, Eigen and our public headers;
- tests include no other test folder's files and no private header but their own stage's.

Exit status 0 when the house matches, 1 with one line per violation otherwise.
Usage: tools/check_architecture.py [REPO_ROOT]
"""
import os
import re
import sys

ROOT = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
problems = []

# Third-party include prefixes and the name the design table uses for each.
THIRD_PARTY = {
    "Eigen/": "Eigen", "opencv2/": "OpenCV", "pcl/": "PCL", "ceres/": "Ceres", "nlohmann/": "nlohmann-json",
    "exiv2/": "exiv2", "libheif/": "libheif", "dxflib/": "dxflib", "sqlite3.h": "SQLite", "CLI/": "CLI11", "omp.h": "OpenMP", "gtest/": "GoogleTest",
}
POSIX = ("sys/", "unistd.h", "fcntl.h", "signal.h", "spawn.h", "poll.h", "errno.h", "wait.h", "dirent.h")
# Top-level public headers that belong to the common library (the rest are named after theirs).
COMMON_HEADERS = {"error", "progress", "similarity", "threads", "stopwatch", "options", "version", "temp_files", "peak_memory"}


def read(path):
    with open(path, encoding="utf-8", errors="replace") as f:
        return f.read()


def design_table():
    """Rows of docs/design.md's architecture table: (library, folder, deps, third_party)."""
    text = read(os.path.join(ROOT, "docs", "design.md"))
    m = re.search(r"<!-- architecture -->(.*?)<!-- /architecture -->", text, re.S)
    if not m:
        problems.append("docs/design.md: no <!-- architecture --> table")
        return []
    rows = []
    for line in m.group(1).splitlines():
        cells = [c.strip().strip("`") for c in line.strip().strip("|").split("|")]
        if len(cells) < 4 or cells[0] in ("library", "") or set(cells[0]) <= set("-: "):
            continue
        split = lambda c: set() if c in ("", "-", "none") else {x.strip().strip("`") for x in c.split(",")}
        rows.append((cells[0], cells[1].rstrip("/"), split(cells[2]), split(cells[3])))
    return rows


def cmake_libraries():
    """{library: (folder, set of our deps, set of source files)} from src/**/CMakeLists.txt."""
    libs = {}
    for dirpath, _, files in os.walk(os.path.join(ROOT, "src")):
        if "CMakeLists.txt" not in files:
            continue
        text = re.sub(r"#[^\n]*", "", read(os.path.join(dirpath, "CMakeLists.txt")))
        for m in re.finditer(r"metricsfm_add_stage\(\s*(\w+)\s+SOURCES(.*?)DEPS(.*?)\)", text, re.S):
            name, sources, deps = m.group(1), m.group(2).split(), m.group(3).split()
            files_of = {os.path.normpath(os.path.join(dirpath, s)) for s in sources if not s.startswith("$")}
            folder = os.path.relpath(os.path.dirname(next(iter(files_of))) if files_of else dirpath, ROOT)
            ours = {d[len("metricsfm_"):] for d in deps if d.startswith("metricsfm_")}
            libs[name] = (folder, ours, files_of)
        for m in re.finditer(r"target_link_libraries\(\s*metricsfm_(\w+)\s+(?:PUBLIC|PRIVATE)(.*?)\)", text, re.S):
            if m.group(1) in libs:
                libs[m.group(1)][1].update(d[len("metricsfm_"):] for d in m.group(2).split() if d.startswith("metricsfm_"))
        m = re.search(r"add_executable\(\s*metricsfm\s+(.*?)\)", text, re.S)
        if m:
            link = re.search(r"target_link_libraries\(\s*metricsfm\s+PRIVATE(.*?)\)", text, re.S)
            deps = {d[len("metricsfm_"):] for d in (link.group(1).split() if link else []) if d.startswith("metricsfm_")}
            files_of = {os.path.normpath(os.path.join(dirpath, s)) for s in m.group(1).split()}
            if "cli" in libs:  # the program is main() over the cli library: its file belongs to it
                libs["cli"][2].update(files_of)
            else:
                libs["cli"] = ("src/cli", deps, files_of)
    return libs


def header_owner(include, libs):
    """The library a "metricsfm/..." header belongs to, or None."""
    rel = include[len("metricsfm/"):]
    if rel.startswith("internal/"):
        return "io"
    if "/" in rel:
        return rel.split("/", 1)[0]
    stem = rel.rsplit(".", 1)[0]
    if stem in COMMON_HEADERS:
        return "common"
    return stem if stem in libs else None


def includes(path):
    for n, line in enumerate(read(path).splitlines(), 1):
        m = re.match(r'\s*#\s*include\s*([<"])([^>"]+)[>"]', line)
        if m:
            yield n, m.group(1), m.group(2)


def third_party_of(name):
    for prefix, lib in THIRD_PARTY.items():
        if name.startswith(prefix):
            return lib
    return None


USED_THIRD_PARTY = {}  # library -> third-party names its sources include


def generated_here(folder, name):
    """A file the build generates from one of this folder's sources: X_js.inc from X.js (a script
    compiled in as a string literal)."""
    return name.endswith("_js.inc") and os.path.exists(os.path.join(folder, name[: -len("_js.inc")] + ".js"))


def check_file(path, lib, libs, allowed_third_party, public):
    rel = os.path.relpath(path, ROOT)
    own_deps = libs[lib][1] | {lib} if lib in libs else {lib}
    for n, kind, name in includes(path):
        where = f"{rel}:{n}: #include {kind}{name}"
        if kind == '"':
            if name.startswith("metricsfm/"):
                if not os.path.exists(os.path.join(ROOT, "include", name)):
                    problems.append(f"{where}: no such public header")
                    continue
                owner = header_owner(name, libs)
                if owner is None:
                    problems.append(f"{where}: header of no known library")
                elif owner not in own_deps:
                    problems.append(f"{where}: metricsfm_{lib} does not declare metricsfm_{owner}")
                if public and name.startswith("metricsfm/internal/"):
                    problems.append(f"{where}: a public header includes an internal one")
            elif "/" in name or not (os.path.exists(os.path.join(os.path.dirname(path), name)) or
                                     generated_here(os.path.dirname(path), name)):
                problems.append(f"{where}: not a header of this folder (another folder's private header?)")
            elif public:
                problems.append(f"{where}: a public header includes a private one")
            continue
        tp = third_party_of(name)
        if tp is None:
            if "/" in name and not name.startswith(POSIX):
                problems.append(f"{where}: unknown third-party header (add it to THIRD_PARTY)")
            continue
        if not public:
            USED_THIRD_PARTY.setdefault(lib, set()).add(tp)
        if public and tp != "Eigen":
            problems.append(f"{where}: public headers carry no third-party types but Eigen's")
        elif not public and tp not in allowed_third_party:
            problems.append(f"{where}: {tp} is not allowed in {lib} (docs/design.md)")


def check_tests():
    """A test includes our public headers, tests/support's ("support/..."), its own folder's files and
    (white-box unit tests) the private headers of the stage it mirrors, src/<stage>/; nothing else."""
    tests = os.path.join(ROOT, "tests")
    for dirpath, _, files in os.walk(tests):
        stage = os.path.relpath(dirpath, tests).split(os.sep)[0]
        for f in files:
            if not f.endswith((".cpp", ".hpp")):
                continue
            path = os.path.join(dirpath, f)
            for n, kind, name in includes(path):
                if kind != '"' or name.startswith(("metricsfm/", "support/")):
                    continue
                where = f"{os.path.relpath(path, ROOT)}:{n}: #include {kind}{name}"
                own = os.path.exists(os.path.join(dirpath, name)) and not name.startswith("..")
                mirrored = stage != "support" and "/" not in name and os.path.exists(os.path.join(ROOT, "src", stage, name))
                if not (own or mirrored):
                    problems.append(f"{where}: a test includes public headers, tests/support and its own stage's "
                                    "private headers only")


def main():
    table = design_table()
    libs = cmake_libraries()
    order = [row[0] for row in table]
    for lib, folder, deps, _ in table:
        if lib not in libs:
            problems.append(f"docs/design.md: library {lib} is not built (src/**/CMakeLists.txt)")
            continue
        if libs[lib][1] != deps:
            problems.append(f"docs/design.md: {lib} depends on {sorted(deps)} in the table, "
                            f"on {sorted(libs[lib][1])} in CMake")
        for d in libs[lib][1]:
            if d in order and order.index(d) >= order.index(lib):
                problems.append(f"{lib} depends on {d}, which is not above it in docs/design.md (dependencies point down)")
        if os.path.normpath(libs[lib][0]) != os.path.normpath(folder):
            problems.append(f"docs/design.md: {lib} lives in {libs[lib][0]}, not {folder}")
    for lib in libs:
        if lib not in order:
            problems.append(f"docs/design.md: library {lib} is missing from the architecture table")
    third_party = {row[0]: row[3] for row in table}
    for lib, (folder, _, files) in libs.items():
        folder_files = set(files)
        src_dir = os.path.join(ROOT, folder)
        for f in os.listdir(src_dir):
            if f.endswith((".cpp", ".hpp")):
                folder_files.add(os.path.join(src_dir, f))
        for path in sorted(folder_files):
            if os.path.exists(path) and path.endswith((".cpp", ".hpp")):
                check_file(path, lib, libs, third_party.get(lib, set()), False)
    for dirpath, _, files in os.walk(os.path.join(ROOT, "include", "metricsfm")):
        for f in files:
            path = os.path.join(dirpath, f)
            owner = header_owner(os.path.relpath(path, os.path.join(ROOT, "include")), libs)
            if owner is None:
                problems.append(f"{os.path.relpath(path, ROOT)}: header of no known library")
                continue
            internal = "internal" in os.path.relpath(path, ROOT).split(os.sep)
            check_file(path, owner, libs, third_party.get(owner, set()), not internal)
    for lib, _, _, allowed in table:
        unused = allowed - USED_THIRD_PARTY.get(lib, set()) - {"Eigen"}
        if unused:
            problems.append(f"docs/design.md: {lib} is allowed {sorted(unused)} but includes none of it (keep the table exact)")
    check_tests()
    for p in problems:
        print(p)
    if problems:
        print(f"check_architecture: {len(problems)} violation(s)")
        return 1
    print(f"check_architecture: {len(libs)} libraries match docs/design.md; includes follow the declared dependencies")
    return 0


if __name__ == "__main__":
    sys.exit(main())
