"""``telecam report``: the figures and the HTML page of a study run with people.

:func:`analyze_study` (from :mod:`telecam.lab.analysis`) gives the result object;
:func:`write_study_report` writes into a folder:

- ``result.json``; ``trials.csv`` and ``answers.csv`` (the stored tables, when given);
- ``fig6_tlx.png``, ``fig6_control.png`` (Study 1: box plots of the TLX subscales and the
  control-experience scales per condition, stars for the tests of ``auto`` against each other
  condition) or ``fig9.png``, ``fig10a.png``, ``fig10b.png`` (Study 2: the same per group, All,
  G_A and G_M, and the pick / place / total time per group);
- ``fig7.png`` (the trial measures per condition), ``fig8.png`` (the ranking, Study 1),
  ``fig11.png`` (the views before the final actions, when the trials carry them);
- ``report.html``: one self-contained page (PNGs embedded) from :mod:`telecam.study.report`, with
  the participants' progress, the questionnaires, the ranking and the demographics before the
  trial measures, the statistics and (Study 2) Tables 3 and 4.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from markupsafe import Markup

from telecam.errors import DataError
from telecam.lab.analysis import GROUPED_DESIGNS, analyze_study
from telecam.lab.questionnaires import CONTROL, LIKERT_MAX, LIKERT_MIN, SCALE_TITLES, TLX
from telecam.study.plots import NAMES, plot_boxes, plot_fig7, plot_fig11, plot_ranking, stars
from telecam.study.report import html_fragment, html_image, html_table, render_report
from telecam.study.stats import mean_sd_text

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["analyze_study", "prepare_out", "write_study_report"]

_TITLE = "telecam study with people"
_LIKERT_YLIM = (LIKERT_MIN - 0.3, LIKERT_MAX + 0.3)
_TLX_ALPHA = "NASA-TLX (its six subscales as one scale)"
_QUESTIONNAIRE_NOTE = (
    "<h2>Questionnaires (Figs. 6, 9, 10)</h2><p class='note'>Scores are the means of a scale's items, 1..7, "
    "reverse items reversed; TLX: higher = more load, control experience: higher = better. Stars follow "
    "<code>p_used</code>: Bonferroni-corrected p, except goal understanding in Study 1 (uncorrected, as the "
    "paper).</p>"
)
_TIMES = {"pick_time": "Pick time (s)", "place_time": "Place time (s)", "task_time": "Total time (s)"}


def prepare_out(out_dir: str | Path) -> Path:
    """``out_dir`` as a folder ready for writing (created when missing); a :class:`DataError`
    when it is a file or cannot be created."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise DataError("not a folder", where=str(out))
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise DataError(f"cannot create the output folder ({e.strerror})", where=str(out)) from None
    return out


def _values(scores: Mapping[str, Mapping[str, float]], cond: str, ids: Any = None) -> list[float]:
    return [s[cond] for p, s in scores.items() if cond in s and (ids is None or p in ids)]


def _panels(
    result: Mapping[str, Any], scales: list[str], groups: Mapping[str, Any]
) -> tuple[dict[str, Any], dict[tuple[str, str, str], str]]:
    """Box data ``{title: {group: {condition: values}}}`` and the stars of the tests against the reference."""
    conds, q = result["conditions"], result["questionnaires"]
    panels: dict[str, Any] = {}
    marks: dict[tuple[str, str, str], str] = {}
    for s in scales:
        entry = q["scales"][s]
        title = entry["title"]
        panels[title] = {g: {c: _values(entry["scores"], c, ids) for c in conds} for g, ids in groups.items()}
        for g in groups:
            pairs = entry["pairs"] if g in ("", "All") else entry.get("groups", {}).get(g, {}).get("pairs", {})
            for r in pairs.values():
                marks[(title, g, r["other"])] = stars(r.get(entry["p_used"]))
    return panels, marks


def _figures(result: Mapping[str, Any], out: Path, trials: pd.DataFrame | None) -> list[Path]:
    files: list[Path] = []
    q = result["questionnaires"]
    grouped = result["design"] in GROUPED_DESIGNS
    assist = result.get("assist") or {}
    groups: dict[str, Any] = {"": None}
    if grouped:
        groups = {"All": None, "G_A": set(assist.get("G_A", ())), "G_M": set(assist.get("G_M", ()))}
    names = ("fig9", "fig10a") if grouped else ("fig6_tlx", "fig6_control")
    for name, questionnaire in zip(names, (TLX, CONTROL), strict=True):
        scales = [s for s in questionnaire.scales if s in q["scales"]]
        if scales:
            panels, marks = _panels(result, scales, groups)
            path = out / f"{name}.png"
            title = f"{questionnaire.title} ({questionnaire.scored})"
            files.append(plot_boxes(panels, path, title=title, marks=marks, ylim=_LIKERT_YLIM, columns=6))
    means = result.get("participant_means", {})
    if grouped and means:
        panels = {label: {g: {c: _values(means[m], c, ids) for c in result["conditions"]} for g, ids in groups.items()}
                  for m, label in _TIMES.items() if m in means}  # fmt: skip
        table3 = assist.get("table3", {})
        marks = {(label, g, "manual"): stars(table3.get(g, {}).get(m, {}).get("p")) for m, label in _TIMES.items()
                 for g in groups}  # fmt: skip
        title = "Task performance per group (participant means; stars: Table 3's paired t-tests)"
        files.append(plot_boxes(panels, out / "fig10b.png", title=title, marks=marks))
    if any(s.get("n") for s in result["modes"].values()):
        files.append(plot_fig7(result["modes"], out / "fig7.png"))
    ranking = result.get("ranking")
    if ranking and ranking["n"]:
        files.append(plot_ranking(ranking["counts"], out / "fig8.png"))
    visits = result.get("visits", {})
    if trials is not None and ("pick_intersection" in visits or "place_intersection" in visits):
        files.append(plot_fig11(trials, out / "fig11.png", visits["predicted"]))
    return files


def _progress_html(result: Mapping[str, Any]) -> Markup:
    rows = [[p["participant"], " > ".join(NAMES.get(c, c) for c in p["order"]), f"{p['progress']} / {p['steps']}",
             p["finished"], p["next"], p["trials"], p["answered_steps"]] for p in result["progress"]]  # fmt: skip
    header = ["participant", "order", "steps done", "finished", "next step", "trials", "steps answered"]
    return html_fragment(
        "<h2>Participants</h2><p>{{ finished }} of {{ n }} finished.</p>{{ table }}<p class='note'>{{ rule }}</p>",
        finished=result["finished"], n=len(rows), table=html_table(header, rows), rule=result["rule"],
    )  # fmt: skip


def _questionnaire_html(result: Mapping[str, Any], figures: list[Path]) -> Markup:
    q, conds = result["questionnaires"], result["conditions"]
    out = [Markup(_QUESTIONNAIRE_NOTE)]
    rows: list[list[Any]] = []
    for e in q["scales"].values():
        blocks = {"All": e["summary"], **{g: v["summary"] for g, v in e.get("groups", {}).items()}}
        rows.extend(
            [e["title"], g, *[mean_sd_text(summary[c]["mean"], summary[c]["sd"]) for c in conds]]
            for g, summary in blocks.items()
        )
    out.append(html_table(["scale", "group", *[f"{NAMES.get(c, c)} M (SD)" for c in conds]], rows))
    anova = [[e["title"], a.get("F"), a.get("df_num"), a.get("df_den"), a.get("p"), a.get("eta_p2"), a.get("note")]
             for e in q["scales"].values() if (a := e.get("anova"))]  # fmt: skip
    if anova:
        out.append(Markup("<h3>One-way repeated-measures ANOVA</h3>"))
        out.append(html_table(["scale", "F", "df", "df error", "p", "partial eta^2", "note"], anova))
    pairs = []
    for e in q["scales"].values():
        blocks = {"All": e["pairs"], **{g: v["pairs"] for g, v in e.get("groups", {}).items()}}
        for group, tests in blocks.items():
            for name, r in tests.items():
                cells = [r.get(k) for k in ("n", "mean_reference", "mean_other", "t", "p", "p_bonferroni")]
                pairs.append([e["title"], group, name, *cells, e["p_used"], r.get("dz"), r.get("power")])
    out.append(Markup("<h3>Paired t-tests</h3>"))
    out.append(html_table(["scale", "group", "comparison", "n", "M ref", "M other", "t", "p", "p Bonferroni",
                           "p used", "d_z", "power"], pairs))  # fmt: skip
    alpha = [[SCALE_TITLES.get(k, _TLX_ALPHA), v["items"], v["responses"], v["alpha"]] for k, v in q["alpha"].items()]
    out.append(Markup("<h3>Cronbach's alpha (all participant x condition responses)</h3>"))
    out.append(html_table(["scale", "items", "responses", "alpha"], alpha))
    out.extend(html_image(p) for p in figures if p.stem.startswith(("fig6", "fig9", "fig10")))
    return Markup("").join(out)


def _ranking_html(ranking: Mapping[str, Any], figures: list[Path]) -> Markup:
    k = max((len(v) for v in ranking["counts"].values()), default=0)
    rows = [[NAMES.get(c, c), *v, ranking["mean_rank"][c]] for c, v in ranking["counts"].items()]
    table = html_table(["condition", *[f"rank {r}" for r in range(1, k + 1)], "mean rank"], rows)
    images = Markup("").join(html_image(p) for p in figures if p.stem == "fig8")
    return html_fragment(
        "<h2>Preference ranking (Fig. 8)</h2><p>{{ n }} participants ranked.</p>{{ table }}{{ images }}",
        n=ranking["n"], table=table, images=images,
    )  # fmt: skip


def _demographics_html(demo: Mapping[str, Any]) -> Markup:
    rows: list[list[Any]] = []
    for key, v in demo.items():
        if key == "n":
            continue
        if "mean" in v:
            sd = "-" if v["sd"] is None else v["sd"]
            rows.append([key, f"M {v['mean']}, SD {sd}, range {v['min']}-{v['max']} (n = {v['n']})"])
        else:
            rows.append([key, ", ".join(f"{c}: {n}" for c, n in v.items())])
    return html_fragment(
        "<h2>Demographics</h2><p>{{ n }} participants answered.</p>{{ table }}",
        n=demo["n"], table=html_table(["field", "answers"], rows),
    )  # fmt: skip


def write_study_report(
    result: Mapping[str, Any],
    out_dir: str | Path,
    *,
    trials: pd.DataFrame | None = None,
    answers: pd.DataFrame | None = None,
) -> Path:
    """Write ``result.json``, the figures and ``report.html`` (and ``trials.csv`` /
    ``answers.csv`` when given) into ``out_dir``; returns the path of ``report.html``."""
    out = prepare_out(out_dir)
    (out / "result.json").write_text(json.dumps(result, indent=1), encoding="utf-8")
    if trials is not None:
        trials.to_csv(out / "trials.csv", index=False)
    if answers is not None:
        answers.to_csv(out / "answers.csv", index=False)
    figures = _figures(result, out, trials)
    sections = [_progress_html(result), _questionnaire_html(result, figures)]
    if result.get("ranking"):
        sections.append(_ranking_html(result["ranking"], figures))
    sections.append(_demographics_html(result["demographics"]))
    page = render_report(result, figures, f"{_TITLE}: {result['design']}", sections=sections)
    path = out / "report.html"
    path.write_text(page, encoding="utf-8")
    return path
