"""``adaug export-fmu`` and ``adaug codegen`` on the command line."""

import json

import pytest
from fmpy.validation import validate_fmu

from adaug.cli import main
from adaug.sim import find_compiler

pytestmark = pytest.mark.skipif(find_compiler() is None, reason="needs a C compiler")


@pytest.mark.slow  # exports and compiles an FMU
def test_export_fmu_writes_a_valid_fmu_and_reports_it(tmp_path, capsys):
    out = tmp_path / "sub" / "ctl.fmu"
    rc = main(["export-fmu", "cart-pendulum", "--what", "controller", "--fmi", "3", "-o",
               str(out), "--json"])
    assert rc == 0
    data = json.loads(capsys.readouterr().out)
    assert data["path"] == str(out) and data["fmi"] == 3 and out.stat().st_size == data[
        "size_bytes"]
    assert set(data["value_references"]) >= {"x", "theta", "y_c", "u", "adaptive", "Gamma_M"}
    assert validate_fmu(str(out)) == []
    assert [p.name for p in out.parent.iterdir()] == ["ctl.fmu"]  # no temporary left


def test_export_fmu_error_is_one_line_and_exit_2(tmp_path, capsys):
    rc = main(["export-fmu", "cart-pendulum", "-o", str(tmp_path / "loop.zip")])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and "must end in .fmu" in err
    assert not list(tmp_path.iterdir())


def test_codegen_writes_c_header_and_readme(tmp_path, capsys):
    rc = main(["codegen", "torsional-bottom", "-o", str(tmp_path)])
    assert rc == 0
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["README.md", "adaug_torsional_bottom.c", "adaug_torsional_bottom.h"]
    assert "adaug_torsional_bottom_init/_step/_reset" in capsys.readouterr().out
