"""The online trainer process, the default model, and the station's commands."""

from __future__ import annotations

import json
import os
import socket
import time
from pathlib import Path

import pytest

from telecam.cli import main
from telecam.data.jsonl import read_sequences
from telecam.data.sqlite import SequenceStore
from telecam.lifecycle.default_model import RECIPE_FILE, ensure_default_model, recipe_commands, reproduce_command
from telecam.lifecycle.serving import load_predictor
from telecam.lifecycle.supervisor import OnlineTrainer
from telecam.lifecycle.trainer import TrainerSettings, latest_checkpoint
from telecam.model.checkpoint import load_checkpoint
from telecam.model.config import ModelConfig
from telecam.operators import generate
from tests.station.station_helpers import TINY_CONFIG


def _wait_for(predicate, timeout: float, what: str):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what}")


@pytest.mark.slow
def test_trainer_process_learns_from_the_growing_database(tmp_path) -> None:
    db, out = tmp_path / "s.db", tmp_path / "models"
    seqs = generate(5, seed=1)
    with SequenceStore(db) as store:
        for s in seqs[:3]:
            store.add(s)
        settings = TrainerSettings(db=str(db), out=str(out), model=ModelConfig(**TINY_CONFIG).to_json(),  # type: ignore[arg-type]
                                   train={"epochs": 1}, first_version=3, poll_s=0.1)  # fmt: skip
        trainer = OnlineTrainer(settings)
        trainer.start()
        try:
            version, folder = _wait_for(lambda: latest_checkpoint(out), 90, "the first checkpoint")
            assert os.getpriority(os.PRIO_PROCESS, trainer.pid) > os.getpriority(os.PRIO_PROCESS, 0)  # niced
            if hasattr(os, "SCHED_IDLE"):
                assert os.sched_getscheduler(trainer.pid) == os.SCHED_IDLE
            _, loaded = load_predictor(folder)
            assert (version, loaded, folder.name) == (3, 3, "v0003")
            for s in seqs[3:]:
                store.add(s)

            def grown() -> dict | None:  # the trainer may poll between the two adds: v4 of 4 records, then v5
                latest = latest_checkpoint(out)
                info = load_checkpoint(latest[1])[2] if latest and latest[0] >= 4 else None
                return info if info and info["db_records"] == 5 else None

            info = _wait_for(grown, 60, "a checkpoint of the grown database")
            assert info["version"] >= 4
        finally:
            trainer.stop()
    assert not trainer.alive
    assert not any(p.name.endswith(".tmp") for p in out.iterdir())


def test_default_model_is_made_by_the_printed_commands_once(tmp_path) -> None:
    said: list[str] = []
    folder = tmp_path / "default"
    made = ensure_default_model(folder, recipe={"n": 8}, say=said.append, extra_train_args=("--epochs", "1"))
    assert made == folder and (folder / RECIPE_FILE).is_file()
    assert reproduce_command(folder, {"n": 8}) in said[1]
    assert "precision auto ->" in said[0]
    assert any(line.strip().startswith("epoch 1/1: ") and "s left" in line for line in said)  # the progress
    assert said[-1].strip().startswith("done in ")
    assert len(read_sequences(folder / "demonstrations.jsonl").sequences) == 8
    # the library calls make what the printed commands make, to the bit
    cli = tmp_path / "cli"
    for argv in recipe_commands(cli, {"n": 8}):
        assert main([*argv, "--epochs", "1", "--quiet"] if argv[0] == "train" else argv) == 0
    from safetensors.torch import load_file

    want, got = load_file(str(cli / "model.safetensors")), load_file(str(folder / "model.safetensors"))
    assert want.keys() == got.keys() and all(bool((want[k] == got[k]).all()) for k in want)
    predictor, version = load_predictor(folder)
    assert version == 0 and predictor.config.variant  # type: ignore[attr-defined] == "contrastive-2s"
    stamp = (folder / "model.safetensors").stat().st_mtime_ns
    said.clear()
    assert ensure_default_model(folder, recipe={"n": 8}, say=said.append, extra_train_args=("--epochs", "1")) == folder
    assert said == [] and (folder / "model.safetensors").stat().st_mtime_ns == stamp  # reused, not retrained
    # a cache made by a telecam with other training defaults (or features, or operators) is remade
    recipe = json.loads((folder / RECIPE_FILE).read_text())
    assert {"features", "operators", "model_defaults", "train_defaults"} <= set(recipe)
    batch = recipe["train_defaults"]["batch_size"]
    recipe["train_defaults"]["batch_size"] = batch + 1
    (folder / RECIPE_FILE).write_text(json.dumps(recipe))
    assert ensure_default_model(folder, recipe={"n": 8}, say=said.append, extra_train_args=("--epochs", "1")) == folder
    assert said and json.loads((folder / RECIPE_FILE).read_text())["train_defaults"]["batch_size"] == batch
    assert recipe_commands("m")[1][:2] == ["train", "--data"]


def test_serve_refuses_to_listen_off_loopback_without_a_token(capsys) -> None:
    assert main(["serve", "--host", "0.0.0.0", "--model", "nowhere"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "needs an access token" in err[0]


def test_serve_says_so_when_the_port_is_taken(tmp_path, capsys) -> None:
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        assert main(["serve", "--port", str(port), "--model", "nowhere", "--db", str(tmp_path / "x.db")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"cannot listen on 127.0.0.1:{port}" in err[0]
    assert not (tmp_path / "x.db").exists()  # refused before anything was opened


def test_export_writes_the_database_as_jsonl_and_train_reads_it(tmp_path, capsys) -> None:
    db, out = tmp_path / "e.db", tmp_path / "e.jsonl"
    seqs = generate(4, seed=2)
    with SequenceStore(db) as store:
        for s in seqs:
            store.add(s)
    assert main(["export", "--db", str(db), "--out", str(out)]) == 0
    assert [s.to_dict() for s in read_sequences(out).sequences] == [s.to_dict() for s in seqs]
    assert main(["train", "--db", str(db), "--epochs", "1", "--quiet", "--out", str(tmp_path / "m")]) == 0
    assert "on 4 sequences" in capsys.readouterr().out
    empty = tmp_path / "empty.db"
    SequenceStore(empty).close()
    assert main(["export", "--db", str(empty), "--out", str(out)]) == 2
    assert "no recorded sequences" in capsys.readouterr().err
    assert main(["export", "--db", str(Path(tmp_path / "none.db")), "--out", str(out)]) == 2
