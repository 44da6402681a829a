"""``telecam station-soak``: the real command against a real ``telecam serve``, for seconds."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from telecam.cli import main
from telecam.errors import ConfigError
from telecam.station.benchmarks.soak import SoakSettings, format_soak
from tests.station.station_helpers import make_tiny_model


@pytest.mark.slow
def test_the_soak_command_drives_sessions_and_accounts_for_every_record(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    model = make_tiny_model(tmp_path / "model")
    argv = ["station-soak", "--sessions", "2", "--minutes", "0.15", "--warmup-s", "1", "--width", "64",
            "--height", "36", "--model", str(model), "--kill-trainer-s", "2", "--json"]  # fmt: skip
    assert main(argv) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["settings"]["sessions"] == 2 and len(r["sessions"]) == 2
    assert all(s["fps"] > 0 and s["made"] >= 1 for s in r["sessions"])
    # the station's own counters were read for each session (unread, the whole 9 s would count as below 25)
    assert all(s["server_produced_longest_below_s"] < 5 and s["server_sent_longest_below_s"] < 9 for s in r["sessions"])
    rec = r["records"]
    assert rec["made"] >= 2 and rec["acknowledged"] == rec["made"] == rec["stored"]
    assert rec["lost_acknowledged"] == rec["lost_made"] == 0 and rec["fallback_files"] == []
    assert r["delay_ms"]["n"] >= 4 and r["delay_ms"]["p95"] > 0
    assert r["rss_mib"]["start"] > 0 and r["rss_mib"]["end"] > 0 and r["rss_mib"]["growth_pct"] is not None
    killed = r["trainer_killed"]  # the trainer was on, and SIGKILLed 2 s in: both pages were told
    assert killed["killed_pid"] > 0 and killed["pages_told"] >= 2 and r["trainer"]["deaths"] == 1
    assert r["server"]["stopped_whole"] and r["server"]["stop_s"] < 15
    assert r["errors"]["clients"] == [] and r["errors"]["server"] == []
    assert r["errors"]["server_log"] and all("trainer" in line for line in r["errors"]["server_log"])
    text = format_soak(r)  # the same figures as text
    assert f"records: {rec['made']} made, {rec['acknowledged']} acknowledged, {rec['stored']} stored" in text


def test_the_soak_settings_refuse_bad_values_and_default_to_the_station_s_maximum() -> None:
    assert SoakSettings().n_sessions == 4
    with pytest.raises(ConfigError, match=re.escape("sessions must be 1..64, got 0")):
        SoakSettings(sessions=0)
    with pytest.raises(ConfigError, match="need minutes > 0"):
        SoakSettings(minutes=0)
