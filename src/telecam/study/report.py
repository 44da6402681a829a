"""The study's HTML report: one self-contained page (the PNGs embedded as data URIs) with the
Fig. 7 measures, the statistics, the assistive-camera tables and the run's facts."""

from __future__ import annotations

import base64
import html
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from telecam.study.plots import LABELS, NAMES, plot_fig7, plot_fig11
from telecam.study.stats import mean_sd_text

__all__ = ["html_image", "html_table", "render_report", "write_analysis", "write_report"]

_STYLE = """body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}
table{border-collapse:collapse;margin:0.5em 0 1.5em}td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}
th{background:#f2f2f2}td:first-child,th:first-child{text-align:left}img{max-width:100%}
.note{color:#666;font-size:0.9em}"""


def _fmt(v: Any, digits: int = 3) -> str:
    if v is None:
        return "&ndash;"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.{digits}g}" if abs(v) < 1e-3 and v != 0 else f"{v:.{digits}f}".rstrip("0").rstrip(".")
    return html.escape(str(v))


def html_table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{_fmt(c)}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def html_image(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return f'<p><img alt="{html.escape(path.stem)}" src="data:image/png;base64,{data}"></p>'


def _modes_table(modes: Mapping[str, Mapping[str, Any]], measures: Sequence[str]) -> str:
    rows = []
    for c, s in modes.items():
        cells: list[Any] = [NAMES.get(c, c), s.get("n")]
        for m in measures:
            mean, sd = s.get(m), s.get(f"{m}_sd")
            cells.append(mean_sd_text(mean, sd, 3))
        rows.append(cells)
    return html_table(["mode", "trials", *[LABELS.get(m, m) + " M (SD)" for m in measures]], rows)


def _tests_tables(tests: Mapping[str, Any]) -> str:
    anova = [[m, t["anova"].get("F"), t["anova"].get("df_num"), t["anova"].get("df_den"), t["anova"].get("p"),
              t["anova"].get("eta_p2"), t["anova"].get("note")] for m, t in tests.items()]  # fmt: skip
    pairs = []
    for m, t in tests.items():
        for name, r in t["pairs"].items():
            pairs.append([m, name, r.get("mean_reference"), r.get("mean_other"), r.get("t"), r.get("p"),
                          r.get("p_bonferroni"), r.get("dz"), r.get("power"), r.get("n_for_power")])  # fmt: skip
    return (
        "<h3>One-way repeated-measures ANOVA over the modes</h3>"
        + html_table(["measure", "F", "df", "df error", "p", "partial eta^2", "note"], anova)
        + "<h3>Paired t-tests (Bonferroni) and post hoc power (alpha 0.05)</h3>"
        + html_table(
            ["measure", "comparison", "M ref", "M other", "t", "p", "p Bonferroni", "d_z", "power", "n for 0.8"], pairs
        )
    )


def _assist_tables(a: Mapping[str, Any]) -> str:
    out = [f"<p>Median r_Auto {_fmt(a.get('median'))}: G_A (r_Auto &ge; median) {len(a.get('G_A', []))} "
           f"participants, G_M {len(a.get('G_M', []))}; Welch t-test between the groups: p = "
           f"{_fmt(a.get('group_test', {}).get('p'))}.</p>"]  # fmt: skip
    t4 = a.get("table4", {})
    if t4:
        cols = [c for c in next(iter(t4.values()))]
        rows = [[g, *[mean_sd_text(v["mean"], v["sd"], 3) for v in e.values()]] for g, e in t4.items()]
        out.append("<h3>Table 4: camera time under Assist-Cam (per trial; per camera movement)</h3>")
        out.append(html_table(["group", *cols], rows))
    t3 = a.get("table3", {})
    if t3:
        rows = []
        for g, e in t3.items():
            for m, v in e.items():
                rows.append([g, m, v.get("assist"), v.get("manual"), v.get("reduction"), v.get("p")])
        out.append("<h3>Table 3: task efficiency, Assist-Cam against Manu-Cam</h3>")
        out.append(html_table(["group", "time", "assist (s)", "manual (s)", "reduction", "p"], rows))
    return "".join(out)


def render_report(
    result: Mapping[str, Any],
    figures: Sequence[Path],
    title: str = "telecam simulated study",
    *,
    sections: Sequence[str] = (),
) -> str:
    """The HTML page of ``result`` (the study's JSON object) with the PNG ``figures`` embedded;
    ``sections``: HTML fragments placed after the facts, before the Fig. 7 measures."""
    measures = [m for m in LABELS if any(s.get(m) is not None for s in result["modes"].values())]
    parts = [f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>",
             f"<style>{_STYLE}</style></head><body><h1>{html.escape(title)}</h1>"]  # fmt: skip
    facts = {k: result[k] for k in ("design", "participants", "trials", "reference", "seed") if k in result}
    parts.append(f"<p class='note'>{html.escape(json.dumps(facts))}</p>")
    parts.extend(sections)
    parts.append("<h2>Fig. 7: measures per camera mode</h2>" + _modes_table(result["modes"], measures))
    parts.extend(html_image(p) for p in figures if p.stem.startswith("fig7"))
    parts.append("<h2>Statistics</h2>" + _tests_tables(result["tests"]))
    if result.get("assist"):
        parts.append("<h2>Assist-Cam: acceptance (r_Auto, MPaI)</h2>" + _assist_tables(result["assist"]))
    if result.get("visits"):
        v = result["visits"]
        parts.append("<h2>Fig. 11: viewpoints before the final action</h2>")
        parts.append(f"<p>Agreement of {NAMES.get(v['predicted'], v['predicted'])} with Manu-Cam (histogram "
                     f"intersection over {v['bin_deg']:g}-degree cells, 1 = identical): pick "
                     f"{_fmt(v.get('pick_intersection'))}, place {_fmt(v.get('place_intersection'))}.</p>")  # fmt: skip
        parts.extend(html_image(p) for p in figures if p.stem.startswith("fig11"))
    for key, heading in (
        ("model", "The model"),
        ("timing", "Run time"),
        ("perception", "What the participants perceive"),
    ):
        if key in result:
            parts.append(f"<h2>{heading}</h2><pre>{html.escape(json.dumps(result[key], indent=2))}</pre>")
    if result.get("by_task"):
        parts.append("<h2>Per task</h2>")
        for task, modes in result["by_task"].items():
            parts.append(f"<h3>{html.escape(task)}</h3>" + _modes_table(modes, measures))
    parts.append("</body></html>")
    return "\n".join(parts)


def write_report(result: Mapping[str, Any], out: str | Path, figures: Sequence[Path]) -> Path:
    """Write ``report.html`` into the folder ``out``; returns its path."""
    path = Path(out) / "report.html"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(render_report(result, figures), encoding="utf-8")
    return path


def write_analysis(result: dict[str, Any], rows: Any, out: Path) -> list[Path]:
    """Write ``result.json``, ``fig7.png``, ``fig11.png`` (when there is a predicting condition
    and ``manual``) and ``report.html`` into ``out``, from the ``result`` of the trial ``rows``."""
    out.mkdir(parents=True, exist_ok=True)
    files = [out / "result.json"]
    files[0].write_text(json.dumps(result, indent=2) + "\n")
    figures = [plot_fig7(result["modes"], out / "fig7.png")]
    visits = result.get("visits")
    if visits:
        figures.append(plot_fig11(rows, out / "fig11.png", visits["predicted"], visits["manual"]))
    return [*files, *figures, write_report(result, out, figures)]
