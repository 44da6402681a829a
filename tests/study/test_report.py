"""The study's HTML page: every value from the data escaped, the HTML fragments kept."""

from __future__ import annotations

from telecam.study.report import html_fragment, html_table, render_report


def test_every_value_from_the_data_is_escaped() -> None:
    cell = html_table(["<th>"], [["<td>", None, 0.5, True]])
    row = "<tr><td>&lt;td&gt;</td><td>&ndash;</td><td>0.5</td><td>yes</td></tr>"
    assert str(cell) == f"<table><tr><th>&lt;th&gt;</th></tr>{row}</table>"
    modes = {"<m>": {"n": 1, "task_time": 2.0, "task_time_sd": None}}
    tests = {"task_time": {"anova": {"note": "<b>too few</b>"}, "pairs": {}}}
    result = {"design": "<script>alert(1)</script>", "modes": modes, "tests": tests, "by_task": {"<t>": modes}}
    page = render_report(result, [], "a <title>", sections=[html_fragment("<section>{{ x }}</section>", x="<i>")])
    assert "<script>" not in page and "&lt;script&gt;" in page and "<title>a &lt;title&gt;</title>" in page
    assert "<td>&lt;m&gt;</td><td>1</td><td>2.000 (-)</td>" in page and "<h3>&lt;t&gt;</h3>" in page
    assert "<section>&lt;i&gt;</section>" in page and "&lt;b&gt;too few&lt;/b&gt;" in page
