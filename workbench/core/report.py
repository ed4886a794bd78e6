"""The HTML report: one section per analysis run, figures inline, paper-vs-workbench tables.

The page is self-contained (figures embedded as base64 PNG, no scripts or external styles), so it
reads offline and can be mailed as one file.
"""

from __future__ import annotations

import base64
import html
import json
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from workbench.core import atomic
from workbench.core.runs import PROVENANCE_FILE, load_summary

_STYLE = """
body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}
h1{font-size:1.6em} h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:.8em 0;font-size:.9em}
th,td{border:1px solid #ccc;padding:.3em .6em;text-align:left;vertical-align:top}
th{background:#f3f3f3} td.num{text-align:right;font-variant-numeric:tabular-nums}
.agrees{background:#e3f6e3} .disagrees{background:#fbe1e1} .shown{background:#f4f4f4}
.failed{color:#a00} figure{margin:1em 0} figure img{max-width:100%;border:1px solid #eee}
figcaption{font-size:.85em;color:#555}
pre{background:#f7f7f7;padding:.6em;overflow:auto;font-size:.8em}
.meta{font-size:.8em;color:#666} .role{font-size:.8em;color:#555}
"""


def _fmt(value: Any) -> str:
    if value is None:
        return "n/a"
    if isinstance(value, float):
        if math.isnan(value):
            return "n/a"
        return f"{value:.4g}" if abs(value) < 1e5 else f"{value:.3e}"
    return html.escape(str(value))


def _comparison_table(rows: list[dict[str, Any]]) -> str:
    if not rows:
        return "<p>No paper values to compare in this analysis.</p>"
    head = (
        "<tr><th>quantity</th><th>paper</th><th>workbench</th><th>unit</th><th>tolerance</th>"
        "<th>deviation</th><th>verdict</th><th>role</th><th>source</th></tr>"
    )
    body = []
    for row in rows:
        tol = "" if row["kind"] == "reference" else _fmt(row["tolerance"])
        note = (
            f"<br><span class='role'>{html.escape(row['note'])}</span>" if row.get("note") else ""
        )
        body.append(
            f"<tr class='{row['verdict']}'><td>{html.escape(row['quantity'])}{note}</td>"
            f"<td class='num'>{html.escape(row['paper_text'])}</td>"
            f"<td class='num'>{_fmt(row['measured'])}</td><td>{html.escape(row['unit'])}</td>"
            f"<td class='num'>{tol}</td><td class='num'>{_fmt(row['deviation'])}</td>"
            f"<td>{row['verdict']}</td><td>{row['role'].replace('_', '-')}</td>"
            f"<td>{html.escape(row['source'])}</td></tr>"
        )
    return f"<table>{head}{''.join(body)}</table>"


def _metrics_table(metrics: dict[str, Any]) -> str:
    if not metrics:
        return ""
    rows = "".join(
        f"<tr><td>{html.escape(k)}</td><td class='num'>{_fmt(v)}</td></tr>"
        for k, v in metrics.items()
    )
    return f"<h3>Measured (no paper counterpart)</h3><table>{rows}</table>"


def _figure(run_dir: Path, figure: dict[str, str]) -> str:
    data = base64.b64encode((run_dir / figure["file"]).read_bytes()).decode("ascii")
    caption = html.escape(figure.get("caption", ""))
    return (
        f"<figure><img alt='{html.escape(figure['file'])}' src='data:image/png;base64,{data}'>"
        f"<figcaption>{caption}</figcaption></figure>"
    )


def _provenance_line(run_dir: Path) -> str:
    path = run_dir / PROVENANCE_FILE
    if not path.is_file():
        return ""
    prov = json.loads(path.read_text())
    git = prov.get("git", {})
    commit = (git.get("commit") or "no commit")[:12]
    dirty = " (dirty)" if git.get("dirty") else ""
    drake = prov.get("packages", {}).get("drake", "?")
    return (
        f"<p class='meta'>run folder {html.escape(str(run_dir))} · commit {commit}{dirty} · "
        f"drake {drake} · seed {prov.get('seed')} · wall {prov.get('wall_time_s')} s · "
        f"host {html.escape(str(prov.get('host')))}</p>"
    )


def _section(run_dir: Path, report_dir: Path) -> str:
    summary = load_summary(run_dir)
    title = html.escape(f"{summary['title']} ({summary['analysis']})")
    parts = [
        f"<h2 id='{summary['analysis']}'>{title}</h2>",
        f"<p>Reproduces: {html.escape(summary['reproduces'])}"
        f"{' · quick mode' if summary.get('quick') else ''}</p>",
        _provenance_line(run_dir),
    ]
    if summary["status"] != "ok":
        parts.append(
            f"<p class='failed'>Status: {summary['status']}</p>"
            f"<pre>{html.escape(summary.get('error') or '')}</pre>"
        )
    parts.append(_comparison_table(summary["comparisons"]))
    if summary.get("notes"):
        parts.append(
            "<ul>" + "".join(f"<li>{html.escape(n)}</li>" for n in summary["notes"]) + "</ul>"
        )
    parts.append(_metrics_table(summary.get("metrics", {})))
    parts.extend(_figure(run_dir, fig) for fig in summary.get("figures", []))
    for attachment in summary.get("attachments", []):
        target = (run_dir / attachment["file"]).resolve()
        href = html.escape(Path(os.path.relpath(target, report_dir.resolve())).as_posix())
        parts.append(
            f"<p>Attachment: <a href='{href}'>{html.escape(attachment['file'])}</a> "
            f"&mdash; {html.escape(attachment.get('caption', ''))}</p>"
        )
    if summary.get("tables"):
        links = ", ".join(html.escape(t["file"]) for t in summary["tables"])
        parts.append(f"<p class='meta'>Tables (CSV, in the run folder): {links}</p>")
    return "\n".join(parts)


def _overview(run_dirs: Sequence[Path]) -> str:
    rows = []
    for run_dir in run_dirs:
        s = load_summary(run_dir)
        counts = s.get("counts", {})
        status = (
            s["status"] if s["status"] == "ok" else f"<span class='failed'>{s['status']}</span>"
        )
        rows.append(
            f"<tr><td><a href='#{s['analysis']}'>{html.escape(s['analysis'])}</a></td>"
            f"<td>{status}</td><td class='num'>{counts.get('agrees', 0)}</td>"
            f"<td class='num'>{counts.get('disagrees', 0)}</td>"
            f"<td class='num'>{counts.get('shown', 0)}</td>"
            f"<td class='num'>{s.get('wall_time_s')}</td></tr>"
        )
    return (
        "<table><tr><th>analysis</th><th>status</th><th>agrees</th><th>disagrees</th>"
        "<th>shown only</th><th>wall time [s]</th></tr>" + "".join(rows) + "</table>"
    )


def write_report(run_dirs: Sequence[Path], path: Path, *, title: str = "Workbench report") -> Path:
    """Write the self-contained HTML report of ``run_dirs`` to ``path`` (atomically)."""
    run_dirs = [Path(d) for d in run_dirs]
    body = [
        f"<h1>{html.escape(title)}</h1>",
        "<p>Each paper value is a reference target typed in from the paper; the workbench "
        "value is computed by the model. Verdicts compare them within the stated tolerance. "
        "Roles: reproduced (predicted), calibrated (fitted to this value, so agreement is "
        "not evidence), held-out (predicted with parameters fitted elsewhere).</p>",
        _overview(run_dirs),
    ]
    body.extend(_section(d, Path(path).parent) for d in run_dirs)
    page = (
        f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
        f"<title>{html.escape(title)}</title><style>{_STYLE}</style></head>"
        f"<body>{''.join(body)}</body></html>"
    )
    return atomic.write_text(path, page)
