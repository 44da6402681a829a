"""The study's HTML report: one self-contained page (the PNGs embedded as data URIs) with the
Fig. 7 measures, the statistics, the assistive-camera tables and the run's facts."""

from __future__ import annotations

import base64
import json
from collections.abc import Mapping, Sequence
from functools import cache
from pathlib import Path
from typing import Any

from jinja2 import Environment, FileSystemLoader, Template
from markupsafe import Markup

from telecam.study.plots import LABELS, NAMES, plot_fig7, plot_fig11
from telecam.study.stats import mean_sd_text

__all__ = ["facts_line", "html_fragment", "html_image", "html_table", "render_report", "write_analysis", "write_report"]


def _fmt(v: Any, digits: int = 3) -> str:
    """A table cell's text: numbers to ``digits`` places (significant ones below 1e-3), ``None``
    a dash; escaped by the template."""
    if v is None:
        return Markup("&ndash;")
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.{digits}g}" if abs(v) < 1e-3 and v != 0 else f"{v:.{digits}f}".rstrip("0").rstrip(".")
    return str(v)


@cache
def _env() -> Environment:
    """The templates (``templates/``), every value escaped unless it is already HTML (:class:`Markup`)."""
    env = Environment(loader=FileSystemLoader(Path(__file__).with_name("templates")), autoescape=True)
    env.filters["cell"] = _fmt
    return env


@cache
def _template(source: str) -> Template:
    return _env().from_string(source)


def html_fragment(source: str, **values: Any) -> Markup:
    """The HTML of the template ``source`` (Jinja) with ``values``, each escaped unless it is
    :class:`Markup` (a table, an image, another fragment); ``|cell`` formats a number as a table cell.

    >>> html_fragment("<p>{{ who }} <b>{{ n|cell }}</b></p>", who="<P1>", n=0.12345)
    Markup('<p>&lt;P1&gt; <b>0.123</b></p>')
    """
    return Markup(_template(source).render(**values))


_TABLE = (
    "<table><tr>{% for h in header %}<th>{{ h }}</th>{% endfor %}</tr>"
    "{% for row in rows %}<tr>{% for c in row %}<td>{{ c|cell }}</td>{% endfor %}</tr>{% endfor %}</table>"
)


def html_table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> Markup:
    """A table with the column names ``header`` and the cells ``rows`` (each formatted as by ``|cell``)."""
    return html_fragment(_TABLE, header=header, rows=rows)


_IMAGE = '<p><img alt="{{ alt }}" src="data:image/png;base64,{{ data }}"></p>'


def html_image(path: Path) -> Markup:
    """The PNG at ``path`` embedded as a data URI, in a paragraph of its own."""
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return html_fragment(_IMAGE, alt=path.stem, data=data)


def _modes_table(modes: Mapping[str, Mapping[str, Any]], measures: Sequence[str]) -> Markup:
    rows = []
    for c, s in modes.items():
        cells: list[Any] = [NAMES.get(c, c), s.get("n")]
        cells.extend(mean_sd_text(s.get(m), s.get(f"{m}_sd"), 3) for m in measures)
        rows.append(cells)
    return html_table(["mode", "trials", *[LABELS.get(m, m) + " M (SD)" for m in measures]], rows)


def _tests_tables(tests: Mapping[str, Any]) -> Markup:
    anova = [[m, t["anova"].get("F"), t["anova"].get("df_num"), t["anova"].get("df_den"), t["anova"].get("p"),
              t["anova"].get("eta_p2"), t["anova"].get("note")] for m, t in tests.items()]  # fmt: skip
    pairs = []
    for m, t in tests.items():
        for name, r in t["pairs"].items():
            pairs.append([m, name, r.get("mean_reference"), r.get("mean_other"), r.get("t"), r.get("p"),
                          r.get("p_bonferroni"), r.get("dz"), r.get("power"), r.get("n_for_power")])  # fmt: skip
    return html_fragment(
        "<h3>One-way repeated-measures ANOVA over the modes</h3>{{ anova }}"
        "<h3>Paired t-tests (Bonferroni) and post hoc power (alpha 0.05)</h3>{{ pairs }}",
        anova=html_table(["measure", "F", "df", "df error", "p", "partial eta^2", "note"], anova),
        pairs=html_table(
            ["measure", "comparison", "M ref", "M other", "t", "p", "p Bonferroni", "d_z", "power", "n for 0.8"], pairs
        ),
    )


def _assist_tables(a: Mapping[str, Any]) -> Markup:
    t4, t3 = a.get("table4", {}), a.get("table3", {})
    table4 = table3 = None
    if t4:
        cols = list(next(iter(t4.values())))
        rows = [[g, *[mean_sd_text(v["mean"], v["sd"], 3) for v in e.values()]] for g, e in t4.items()]
        table4 = html_table(["group", *cols], rows)
    if t3:
        rows = [[g, m, v.get("assist"), v.get("manual"), v.get("reduction"), v.get("p")]
                for g, e in t3.items() for m, v in e.items()]  # fmt: skip
        table3 = html_table(["group", "time", "assist (s)", "manual (s)", "reduction", "p"], rows)
    return html_fragment(
        "<p>Median r_Auto {{ median|cell }}: G_A (r_Auto &ge; median) {{ ga }} participants, G_M {{ gm }}; "
        "Welch t-test between the groups: p = {{ p|cell }}.</p>"
        "{% if table4 %}<h3>Table 4: camera time under Assist-Cam (per trial; per camera movement)</h3>"
        "{{ table4 }}{% endif %}"
        "{% if table3 %}<h3>Table 3: task efficiency, Assist-Cam against Manu-Cam</h3>{{ table3 }}{% endif %}",
        median=a.get("median"), ga=len(a.get("G_A", [])), gm=len(a.get("G_M", [])),
        p=a.get("group_test", {}).get("p"), table4=table4, table3=table3,
    )  # fmt: skip


def facts_line(facts: Mapping[str, Any]) -> str:
    """The study's facts as a line for a person (counts in words, singular where one).

    >>> facts_line({"design": "study1", "participants": 1, "trials": 4, "reference": "auto"})
    'study1, 1 participant, 4 trials, tested against auto'
    """
    parts = [str(facts["design"])] if "design" in facts else []
    for key, one in (("participants", "participant"), ("trials", "trial")):
        if key in facts:
            parts.append(f"{facts[key]} {one if facts[key] == 1 else key}")
    if facts.get("reference"):
        parts.append(f"tested against {facts['reference']}")
    if "seed" in facts:
        parts.append(f"seed {facts['seed']}")
    return ", ".join(parts)


def render_report(
    result: Mapping[str, Any],
    figures: Sequence[Path],
    title: str = "telecam simulated study",
    *,
    sections: Sequence[str] = (),
) -> str:
    """The HTML page of ``result`` (the study's JSON object) with the PNG ``figures`` embedded
    (from the template ``templates/report.html``); ``sections``: HTML fragments (made with
    :func:`html_fragment`) placed after the facts, before the Fig. 7 measures."""
    measures = [m for m in LABELS if any(s.get(m) is not None for s in result["modes"].values())]
    facts = {k: result[k] for k in ("design", "participants", "trials", "reference", "seed") if k in result}
    visits = None
    if result.get("visits"):
        v = result["visits"]
        visits = {"name": NAMES.get(v["predicted"], v["predicted"]), "bin": f"{v['bin_deg']:g}",
                  "pick": v.get("pick_intersection"), "place": v.get("place_intersection")}  # fmt: skip
    headings = {"model": "The model", "timing": "Run time", "perception": "What the participants perceive"}
    page = (
        _env()
        .get_template("report.html")
        .render(
            title=title,
            facts=facts_line(facts),
            sections=[Markup(s) for s in sections],
            modes=_modes_table(result["modes"], measures),
            fig7=[html_image(p) for p in figures if p.stem.startswith("fig7")],
            tests=_tests_tables(result["tests"]),
            assist=_assist_tables(result["assist"]) if result.get("assist") else None,
            visits=visits,
            fig11=[html_image(p) for p in figures if p.stem.startswith("fig11")],
            blocks=[(h, json.dumps(result[k], indent=2)) for k, h in headings.items() if k in result],
            by_task=[(task, _modes_table(modes, measures)) for task, modes in (result.get("by_task") or {}).items()],
        )
    )
    return str(page)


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
