"""fmpy's full validation (schema, variables, ModelStructure) and the FMU Manipulation Toolbox's
checker, on every FMU file."""

import pathlib
import subprocess
import sys
import zipfile

import pytest
from fmpy.validation import validate_fmu

from conftest import ALL_FMUS, fmu_file


@pytest.mark.parametrize("name", ALL_FMUS)
def test_validate_fmu_reports_no_problem(name):
    # simulate_fmu(validate=True) skips the model-structure checks: call the validator itself.
    problems = validate_fmu(str(fmu_file(name)))
    assert problems == []


@pytest.mark.parametrize("name", ALL_FMUS)
def test_default_experiment_has_a_step_size(extracted, name):
    experiment = extracted(name).default_experiment
    assert experiment is not None
    start, stop, step = (float(experiment.startTime), float(experiment.stopTime), float(experiment.stepSize))
    assert 0 < step <= stop - start


# The FMU Manipulation Toolbox's checker (`fmutool -check`): the model description against the
# standard's XSD and its semantic rules (names, causality/variability/initial, ModelStructure).
# It exits non-zero on any error it logs.
FMUTOOL = pathlib.Path(sys.executable).with_name("fmutool")


def toolbox_check(path):
    run = subprocess.run(
        [str(FMUTOOL), "-input", str(path), "-check"], capture_output=True, text=True, timeout=120
    )
    return run.returncode, run.stdout + run.stderr


@pytest.mark.parametrize("name", ALL_FMUS)
def test_the_toolbox_checker_reports_no_error(name):
    code, log = toolbox_check(fmu_file(name))
    version = "3" if "fmi3" in name else "2"
    assert code == 0, log
    assert f"compliant with FMI-{version}.0" in log, log
    assert f"No semantic error against the FMI-{version} standard" in log, log


@pytest.mark.parametrize("name", ["drive-fmi2.fmu", "drive-fmi3.fmu"])
def test_the_toolbox_checker_fails_on_a_broken_description(tmp_path, name):
    """The same archive with two variables of one name (a schema-valid, semantically wrong edit):
    the checker must say so and exit non-zero, or the test above could not fail."""
    broken = tmp_path / name
    with zipfile.ZipFile(fmu_file(name)) as source, zipfile.ZipFile(broken, "w") as target:
        for item in source.infolist():
            data = source.read(item)
            if item.filename == "modelDescription.xml":
                text = data.decode()
                assert text.count('name="velocity"') == 1
                data = text.replace('name="velocity"', 'name="position"', 1).encode()
            target.writestr(item, data)
    code, log = toolbox_check(broken)
    assert code != 0, log
    assert "position" in log, log
