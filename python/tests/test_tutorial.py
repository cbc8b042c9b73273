"""docs/tutorial.md, step 8, as written: docs/tutorial/romeo.py balances Romeo (the scenario
shortened). tests/tutorial.rs checks that the page's blocks are that file."""
import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_the_tutorial_python_program_balances_romeo(capsys, monkeypatch):
    monkeypatch.chdir(ROOT)  # its paths are from the repository root
    spec = importlib.util.spec_from_file_location("romeo", ROOT / "docs/tutorial/romeo.py")
    romeo = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(romeo)
    result = romeo.main(short=True)
    assert result.passed and not result.fell
    out = capsys.readouterr().out
    # The first tick: the feet carry the weight (within 1 %).
    line = next(l for l in out.splitlines() if l.startswith("first tick"))
    carried, weight = (float(w) for w in line.split() if w.replace(".", "").isdigit())
    assert abs(carried - weight) < 0.01 * weight, line
    assert "every criterion holds" in out
