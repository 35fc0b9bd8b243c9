"""solve_file on CBF mixed-integer problems with enumerated optima and on file errors."""

import csv
import os

import pytest

import footstep_mpc as fm

from conftest import run_fmpc


def test_footstep_miqcp_cbf_reaches_the_enumerated_optimum(fmpc, tmp_path):
    # `fmpc gen footstep-miqcp` enumerates every segment choice with the interior point and
    # writes the optima to reference.csv; the branch-and-bound must find the same value.
    run_fmpc(fmpc, "gen", "footstep-miqcp", "--out", str(tmp_path), "--count", "3", "--seed", "11", "--steps", "3")
    with open(tmp_path / "reference.csv") as f:
        rows = list(csv.DictReader(f))
    refs = {row["instance"]: float(row["reference_objective"]) for row in rows if row["reference_objective"]}
    assert len(refs) == 3, rows
    for name, optimum in refs.items():
        path = next(p for p in tmp_path.iterdir() if p.name.startswith(name) and p.suffix in (".cbf", ".gz"))
        r = fm.solve_file(str(path))
        assert r.status == "optimal", (name, r.status)
        assert r.gap is not None and r.gap <= 1e-5 and r.nodes >= 1
        assert abs(r.objective - optimum) <= 1e-5 * max(1.0, abs(optimum)), (name, r.objective, optimum)


def test_unreadable_file_raises_with_file_and_line(tmp_path):
    bad = tmp_path / "bad.cbf"
    bad.write_text("VER\n3\n\nOBJSENSE\nMIN\n\nVAR\n2 1\nF 3\n")
    with pytest.raises(ValueError, match=r"bad\.cbf:\d+"):
        fm.solve_file(str(bad))
    with pytest.raises(ValueError):
        fm.solve_file(str(tmp_path / "missing.qps"))
