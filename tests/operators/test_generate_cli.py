from __future__ import annotations

import pytest

from telecam.cli import main
from telecam.data import read_sequences
from telecam.operators import STYLES, generate


def test_generate_writes_a_valid_file(tmp_path, capsys):
    out = tmp_path / "demo.jsonl"
    assert main(["generate", "--n", "40", "--seed", "3", "--style", "lefty", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "wrote 40 sequences" in text and "/s)" in text
    back = read_sequences(out)
    assert len(back.sequences) == 40 and not back.skipped
    assert [s.to_dict() for s in back.sequences] == [s.to_dict() for s in generate(40, 3, "lefty")]


def test_parallel_parts_write_the_same_file(tmp_path, monkeypatch):
    import telecam.cli.generate as cli

    monkeypatch.setattr(cli, "PART", 64)
    one, two = tmp_path / "one.jsonl", tmp_path / "two.jsonl"
    assert main(["generate", "--n", "150", "--seed", "1", "--out", str(one), "--jobs", "1"]) == 0
    assert main(["generate", "--n", "150", "--seed", "1", "--out", str(two), "--jobs", "2"]) == 0
    assert one.read_bytes() == two.read_bytes()


def test_list_styles(capsys):
    assert main(["generate", "--list-styles"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    from telecam.operators.frozen import FAMILIES
    from telecam.operators.tuning import FAMILIES as TUNING

    assert [line.split()[0].rstrip(":") for line in lines] == [*STYLES, *TUNING, *FAMILIES]
    assert all("(tuning)" in line for line in lines[len(STYLES) : len(STYLES) + len(TUNING)])
    assert all("(frozen)" in line for line in lines[len(STYLES) + len(TUNING) :])


def test_generates_a_frozen_family(tmp_path, capsys):
    from telecam.data import read_sequences
    from telecam.operators.frozen import generate as frozen

    out = tmp_path / "f.jsonl"
    assert main(["generate", "--n", "5", "--seed", "3", "--style", "economy", "--out", str(out), "--jobs", "1"]) == 0
    assert "frozen family 'economy'" in capsys.readouterr().out
    got = read_sequences(out).sequences
    assert [s.id for s in got] == [s.id for s in frozen("economy", 5, seed=3)]


@pytest.mark.parametrize(
    "argv",
    [
        ["generate", "--n", "3", "--style", "nobody", "--out", "x.jsonl"],
        ["generate", "--n", "3"],
        ["generate", "--n", "-3", "--out", "x.jsonl"],
        ["generate", "--n", "3", "--out", "x.jsonl", "--jobs", "0"],
    ],
)
def test_bad_arguments_exit_2_with_one_line(argv, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("telecam generate: error:")
    assert not (tmp_path / "x.jsonl").exists()


def test_report_prints_the_ceilings(tmp_path, capsys):
    out = tmp_path / "r.jsonl"
    assert main(["generate", "--n", "60", "--seed", "4", "--out", str(out), "--report"]) == 0
    text = capsys.readouterr().out
    assert "oracle (knows the rule, sees the history)" in text and "stay at v_cur" in text
    assert len(text.strip().splitlines()) == 6
