"""`prrr package --binary PLATFORM=PATH`: libraries of other platforms merged into the FMUs.

Real foreign libraries are built here with Zig (`python -m ziglang cc`, from .venv; scripts/setup
installs it, and a missing Zig fails these tests): a Windows x86-64 DLL, a macOS arm64 dylib and a
Linux AArch64 shared object, each exporting the FMI functions. Which functions: read from the FMI
standard's own headers (fmpy ships them in fmpy/c-code/), grouped by their "Functions for Model
Exchange / Co-Simulation / Scheduled Execution" sections, and kept for the interface types the
FMU's modelDescription.xml declares. Nothing here lists a function name by hand.

Checked: the merged FMUs pass fmpy's validation, hold exactly the expected platform folders with
the library named after the modelIdentifier (the host's library unchanged), list the platforms in
documentation/index.html; a library of the wrong architecture or format, or one missing a
function, is refused with a message naming the file, the platform and the problem.
"""

from __future__ import annotations

import functools
import pathlib
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile

import fmpy
import pytest
from fmpy.validation import validate_fmu

from conftest import ALL_FMUS, fmu_file

HEADERS = pathlib.Path(fmpy.__file__).parent / "c-code"
SECTION = re.compile(r"Functions for (?:FMI2 for )?(Model Exchange|Co-Simulation|Scheduled Execution)")
INTERFACE = {"Model Exchange": "ModelExchange", "Co-Simulation": "CoSimulation", "Scheduled Execution": "ScheduledExecution"}

# (zig target, prrr platform, file name of a model's library, FMI 2 folder or None when FMI 2 has
# none left for it). One library per model: its file name tells `prrr package` which FMU it is for.
FOREIGN = [
    ("x86_64-windows-gnu", "x86_64-windows", "{}.dll", "win64"),
    ("aarch64-macos", "aarch64-darwin", "lib{}.dylib", "darwin64"),
    ("aarch64-linux-gnu", "aarch64-linux", "lib{}.so", None),  # linux64 keeps the x86-64 one
]


def header_functions(version: str) -> dict[str, str]:
    """Every function prototype of fmi{2,3}Functions.h -> its interface type ('' for common)."""
    text = (HEADERS / f"fmi{version}Functions.h").read_text()
    section, functions = "", {}
    prototype = re.compile(rf"FMI{version}_Export\s+\w+TYPE\s+(fmi{version}\w+)\s*;")
    for line in text.splitlines():
        if line.strip() == "Common Functions":
            section = ""
        elif m := SECTION.search(line):
            section = INTERFACE[m.group(1)]
        elif m := prototype.search(line):
            functions[m.group(1)] = section
    return functions


def promised_functions(model_description: str) -> list[str]:
    """The functions the model description promises: common ones and its interface types'."""
    root = ET.fromstring(model_description)
    version = root.get("fmiVersion")[0]
    declared = {child.tag for child in root}
    return [f for f, interface in header_functions(version).items() if interface == "" or interface in declared]


def zig(*args: str) -> None:
    out = subprocess.run([sys.executable, "-m", "ziglang", *args], capture_output=True, text=True)
    assert out.returncode == 0, f"zig {' '.join(args)} failed (is ziglang installed? run scripts/setup):\n{out.stderr}"


def c_library(functions: list[str], marker: str = "") -> str:
    """C source exporting `functions`; `marker` adds a function that makes the bytes differ."""
    lines = ["#if defined(_WIN32)", "#define EXPORT __declspec(dllexport)", "#else",
             '#define EXPORT __attribute__((visibility("default")))', "#endif"]
    lines += [f"EXPORT int {name}(void) {{ return 0; }}" for name in functions]
    if marker:
        lines.append(f"EXPORT int test_library_of_{marker}(void) {{ return 0; }}")
    return "\n".join(lines) + "\n"


def identifiers() -> list[str]:
    """The modelIdentifier of every shipped model."""
    found = set()
    for md in model_descriptions():
        found.add(ET.fromstring(md).find("CoSimulation").get("modelIdentifier"))
    return sorted(found)


def model_descriptions() -> list[str]:
    texts = []
    for name in ALL_FMUS:
        with zipfile.ZipFile(fmu_file(name)) as z:
            texts.append(z.read("modelDescription.xml").decode())
    return texts


@functools.cache
def _foreign_dir(root: str) -> pathlib.Path:
    root_path = pathlib.Path(root)
    # One library per model (distinct bytes), each exporting the union of what the
    # descriptions promise.
    functions = sorted({f for md in model_descriptions() for f in promised_functions(md)})
    assert len(functions) > 50 and "fmi2DoStep" in functions and "fmi3DoStep" in functions
    for zig_target, _, _, _ in FOREIGN:
        (root_path / zig_target).mkdir()
    for identifier in identifiers():
        source = root_path / f"{identifier}.c"
        source.write_text(c_library(functions, identifier))
        for zig_target, _, file, _ in FOREIGN:
            out = root_path / zig_target / file.format(identifier)
            zig("cc", "-target", zig_target, "-shared", "-fPIC", "-O1", "-o", str(out), str(source))
    return root_path


@pytest.fixture(scope="session")
def foreign(tmp_path_factory) -> pathlib.Path:
    return _foreign_dir(str(tmp_path_factory.mktemp("foreign libraries")))


def package(prrr_bin, out: pathlib.Path, binaries: list[str]) -> subprocess.CompletedProcess:
    args = [str(prrr_bin), "package", "--out-dir", str(out)]
    for b in binaries:
        args += ["--binary", b]
    return subprocess.run(args, capture_output=True, text=True)


@pytest.fixture(scope="session")
def merged(prrr_bin, foreign, tmp_path_factory) -> pathlib.Path:
    out = tmp_path_factory.mktemp("merged fmus")
    done = package(prrr_bin, out, [f"{p}={foreign / t / f.format(i)}" for t, p, f, _ in FOREIGN for i in identifiers()])
    assert done.returncode == 0, done.stderr
    return out


def test_the_header_groups_are_read():
    fmi2, fmi3 = header_functions("2"), header_functions("3")
    assert fmi2["fmi2DoStep"] == "CoSimulation" and fmi2["fmi2GetDerivatives"] == "ModelExchange"
    assert fmi2["fmi2Instantiate"] == "" and len(fmi2) == 44
    assert fmi3["fmi3DoStep"] == "CoSimulation" and fmi3["fmi3ActivateModelPartition"] == "ScheduledExecution"
    assert fmi3["fmi3GetFloat64"] == "" and len(fmi3) > 70


@pytest.mark.parametrize("name", ALL_FMUS)
def test_merged_fmus_validate_and_hold_every_platform(merged, foreign, name):
    path = merged / name
    assert validate_fmu(str(path)) == []
    with zipfile.ZipFile(path) as z, zipfile.ZipFile(fmu_file(name)) as shipped:
        md = z.read("modelDescription.xml").decode()
        identifier = ET.fromstring(md).find("CoSimulation").get("modelIdentifier")
        binaries = sorted(n for n in z.namelist() if n.startswith("binaries/"))
        fmi2 = name.endswith("-fmi2.fmu")
        host = f"binaries/{'linux64' if fmi2 else 'x86_64-linux'}/{identifier}.so"
        expected = {host: shipped.read(host)}
        for zig_target, platform, file, fmi2_folder in FOREIGN:
            folder = fmi2_folder if fmi2 else platform
            if folder is None:
                continue
            suffix = pathlib.Path(file).suffix
            # This model's own library, not the other model's.
            expected[f"binaries/{folder}/{identifier}{suffix}"] = (foreign / zig_target / file.format(identifier)).read_bytes()
        assert binaries == sorted(expected)
        for entry, data in expected.items():
            assert z.read(entry) == data, entry
        html = z.read("documentation/index.html").decode()
        for entry in expected:
            assert entry in html, f"{entry} not listed in documentation/index.html"


def test_a_library_of_another_architecture_is_refused(prrr_bin, foreign, tmp_path):
    # The AArch64 Linux library offered as the macOS one, and as the Windows one.
    arm_linux = foreign / "aarch64-linux-gnu" / "libprrr_drive.so"
    done = package(prrr_bin, tmp_path / "out", [f"aarch64-darwin={arm_linux}"])
    assert done.returncode != 0
    assert str(arm_linux) in done.stderr and "aarch64-darwin" in done.stderr and "MachO" in done.stderr, done.stderr
    dll = foreign / "x86_64-windows-gnu" / "prrr_drive.dll"
    done = package(prrr_bin, tmp_path / "out", [f"aarch64-linux={dll}"])
    assert done.returncode != 0 and "Pe X86_64" in done.stderr and "Elf Aarch64" in done.stderr, done.stderr


def test_a_library_missing_a_promised_function_is_refused(prrr_bin, tmp_path):
    functions = [f for f in promised_functions(model_descriptions()[0]) if f != "fmi2DoStep"]
    (tmp_path / "fmi.c").write_text(c_library(functions + ["fmi3DoStep"]))
    identifier = ET.fromstring(model_descriptions()[0]).find("CoSimulation").get("modelIdentifier")
    lib = tmp_path / f"{identifier}.dll"
    zig("cc", "-target", "x86_64-windows-gnu", "-shared", "-O1", "-o", str(lib), str(tmp_path / "fmi.c"))
    done = package(prrr_bin, tmp_path / "out", [f"x86_64-windows={lib}"])
    assert done.returncode != 0
    assert "fmi2DoStep" in done.stderr and str(lib) in done.stderr, done.stderr


def test_an_unknown_platform_is_refused(prrr_bin, foreign, tmp_path):
    done = package(prrr_bin, tmp_path / "out", [f"win64={foreign / 'x86_64-windows-gnu' / 'prrr_drive.dll'}"])
    assert done.returncode != 0 and "unknown platform" in done.stderr and "x86_64-windows" in done.stderr


def test_a_library_named_after_no_model_is_refused(prrr_bin, foreign, tmp_path):
    odd = tmp_path / "prrr.dll"
    odd.write_bytes((foreign / "x86_64-windows-gnu" / "prrr_drive.dll").read_bytes())
    done = package(prrr_bin, tmp_path / "out", [f"x86_64-windows={odd}"])
    assert done.returncode != 0, done.stderr
    assert "cannot tell which FMU" in done.stderr and str(odd) in done.stderr, done.stderr
    for identifier in identifiers():
        assert identifier in done.stderr, done.stderr
