#!/usr/bin/env python3
"""tiled_ecm used by another project (issue 21): `cmake --install` into a
temporary prefix, then the consumer project of tests/consumer/ built

  * against the install tree with find_package(tiled_ecm CONFIG), using
    tiled_ecm::io (read both formats, write a copy) and tiled_ecm::core (build
    an ECM from a scene through the library);
  * with pkg-config (tiled_ecm-io.pc) and a bare compiler;
  * with add_subdirectory(tiled_ecm) and TECM_IO_ONLY, which must not look for
    CGAL, Embree, EGL or Cairo.

What the consumer reads is compared with h5py's reading of the same files,
its copy and its library build with the installed binary's output (`tiled_ecm
diff`).  The consumer's own code is built with -Werror and would fail under
tiled_ecm's warnings, and has a src/status.h of its own on its include path.

Environment: TECM_BINARY_DIR (the build tree), TECM_SOURCE_DIR.
"""
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile

import h5py

BUILD = pathlib.Path(os.environ["TECM_BINARY_DIR"])
SOURCE = pathlib.Path(os.environ["TECM_SOURCE_DIR"])
CONSUMER = SOURCE / "tests" / "consumer"
failures = []


def run(*args, env=None, cwd=None):
    r = subprocess.run([str(a) for a in args], capture_output=True, text=True, env=env, cwd=cwd)
    if r.returncode != 0:
        sys.stdout.write(r.stdout[-4000:])
        sys.stderr.write(r.stderr[-4000:])
        raise SystemExit(f"FAILED (exit {r.returncode}): {' '.join(str(a) for a in args)}")
    return r.stdout


def expect(cond, what):
    print(("ok      " if cond else "FAILED  ") + what)
    if not cond:
        failures.append(what)


def generator():
    return ["-G", "Ninja"] if shutil.which("ninja") else []


def counts_h5py(path):
    with h5py.File(path, "r") as f:
        return f["ecm/vertices"].shape[0], f["ecm/edges"].shape[0], f["obstacles/segments"].shape[0]


def parse_counts(text):
    out = {}
    for line in text.splitlines():
        name, rest = line.split(": ", 1)
        w = rest.split()
        out[pathlib.Path(name).name] = {w[k]: int(w[k + 1]) for k in range(0, len(w), 2)}
    return out


def check_read(output, f1, f2, how):
    got = parse_counts(output)
    v, e, s = counts_h5py(f1)
    want = {"format": 1, "vertices": v, "edges": e, "segments": s}
    expect(got.get(f1.name) == want, f"{how}: read {f1.name} as h5py does: {got.get(f1.name)} == {want}")
    want2 = dict(want, format=2)
    expect(got.get(f2.name) == want2, f"{how}: read the tile-major {f2.name} joined: {got.get(f2.name)} == {want2}")


def main():
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="tecm_consumer_"))
    try:
        prefix = tmp / "prefix"
        run("cmake", "--install", BUILD, "--prefix", prefix)
        for rel in ["bin/tiled_ecm", "lib/libtiled_ecm_io.so", "include/tiled_ecm/io/ecm_h5.h",
                    "include/tiled_ecm/src/status.h", "include/tiled_ecm/src/pipeline/pipeline.h",
                    "lib/cmake/tiled_ecm/tiled_ecmConfig.cmake", "lib/cmake/tiled_ecm/tiled_ecmConfigVersion.cmake",
                    "lib/pkgconfig/tiled_ecm-io.pc"]:
            expect((prefix / rel).exists(), f"install: {rel}")
        expect(not (prefix / "include/tiled_ecm/src/cli").exists(), "install: the CLI's own headers stay out")

        # Files made by the installed binary.
        exe = prefix / "bin/tiled_ecm"
        scene, f1, f2 = tmp / "city.pri", tmp / "city.ecm.h5", tmp / "city_tiles.ecm.h5"
        run(exe, "gen", "city", "40", "-o", scene, "-q")
        run(exe, scene, "-o", f1, "--tile", "64", "-q")
        run(exe, scene, "-o", f2, "--tile", "64", "--format", "2", "-q")

        # find_package against the install tree: tiled_ecm::io and tiled_ecm::core.
        pkg = tmp / "pkg"
        run("cmake", "-S", CONSUMER, "-B", pkg, *generator(), f"-DCMAKE_PREFIX_PATH={prefix}", "-DCONSUMER_CORE=ON")
        run("cmake", "--build", pkg)
        copy = tmp / "copy.ecm.h5"
        check_read(run(pkg / "read_file", "--copy", copy, f1, f2), f1, f2, "find_package")
        r = subprocess.run([exe, "diff", f1, copy], capture_output=True, text=True)
        expect(r.returncode == 0, f"find_package: the copy written by tiled_ecm::io equals the original (diff: "
               f"exit {r.returncode} {r.stdout.strip()[-200:]})")
        lib_built = tmp / "lib.ecm.h5"
        run(pkg / "build_scene", scene, lib_built, "64")
        r = subprocess.run([exe, "diff", f1, lib_built], capture_output=True, text=True)
        expect(r.returncode == 0, f"find_package: tiled_ecm::core builds the binary's ECM (diff: exit {r.returncode} "
               f"{r.stdout.strip()[-200:]})")
        r = subprocess.run([exe, "check", scene, lib_built, "-q"], capture_output=True, text=True)
        expect(r.returncode == 0, f"find_package: the library's file passes check (exit {r.returncode})")

        # A component that does not exist is an error of find_package.
        bad = tmp / "bad"
        (bad / "src").mkdir(parents=True)
        (bad / "src/CMakeLists.txt").write_text(
            "cmake_minimum_required(VERSION 3.25)\nproject(bad LANGUAGES CXX)\n"
            "find_package(tiled_ecm CONFIG REQUIRED COMPONENTS frob)\n")
        r = subprocess.run(["cmake", "-S", bad / "src", "-B", bad / "build", f"-DCMAKE_PREFIX_PATH={prefix}"],
                           capture_output=True, text=True)
        expect(r.returncode != 0 and "frob" in r.stderr, "find_package: an unknown component fails, naming it")

        # pkg-config and a bare compiler.
        env = dict(os.environ, PKG_CONFIG_PATH=str(prefix / "lib/pkgconfig"))
        flags = run("pkg-config", "--cflags", "--libs", "tiled_ecm-io", env=env).split()
        bare = tmp / "read_file_pc"
        run(os.environ.get("CXX", "c++"), "-std=c++20", "-Werror", "-I", CONSUMER / "include",
            CONSUMER / "read_file.cpp", CONSUMER / "narrowing.cpp", *flags, f"-Wl,-rpath,{prefix / 'lib'}", "-o", bare)
        check_read(run(bare, f1, f2), f1, f2, "pkg-config")

        # add_subdirectory with TECM_IO_ONLY.
        sub = tmp / "sub"
        run("cmake", "-S", CONSUMER, "-B", sub, *generator(), "-DCONSUMER_MODE=subdirectory",
            f"-DTECM_SOURCE_DIR={SOURCE}")
        cache = (sub / "CMakeCache.txt").read_text()
        for dep in ["CGAL_DIR", "embree_DIR", "OPENGL_egl_LIBRARY", "CAIRO_", "GTest_DIR", "Boost_DIR"]:
            expect(dep not in cache, f"add_subdirectory (TECM_IO_ONLY): {dep} was not looked for")
        run("cmake", "--build", sub)
        check_read(run(sub / "read_file", f1, f2), f1, f2, "add_subdirectory")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    if failures:
        print(f"{len(failures)} check(s) failed")
        return 1
    print("all consumer checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
