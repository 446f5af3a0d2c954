"""``report.html``: one self-contained page per run, readable without the run folder or a server.

Figures are embedded as base64 data, so the page can be mailed, attached to an issue or opened
from MLflow's artifact view as it is. It shows what someone reviewing a run looks at first: the
summary, the config choices, the paper's figures the run produced, the small tables (rule usage,
symbols, plans), LLM calls, tokens and cost, timings, and where the run is in MLflow. It only
reads what the stages already wrote; nothing is recomputed here.
"""

from __future__ import annotations

import base64
import datetime as dt
import math
import re
from pathlib import Path
from typing import Any

import jinja2
import pandas as pd
from omegaconf import OmegaConf

REPORT_NAME = "report.html"
MAX_TABLE_ROWS = 60  # a longer CSV (e.g. one row per observation) is shown as a snippet
SNIPPET_ROWS = 12
_FIGURE_ID = re.compile(r"^fig(?P<number>\d+)(?P<panels>[a-z]*)(?:_(?P<rest>.*))?$")

# The paper's captions for the figures the stages draw, keyed by the id in the file name (fig<id>_...).
CAPTIONS: dict[str, str] = {
    "3a": "Odometry recorded while the robot ran the initial actuation sequence.",
    "3bd": "HDBSCAN on the raw odometry (B) and on the scaled-arctangent transformed data (C, D).",
    "4b": "A snippet of odometry with its action symbol candidates.",
    "5a": "Action symbol candidates per cluster with their counts; the green bar is the symbol VSMA chose (Fig. 5B).",
    "6c": "The robot navigating a maze in simulation with the generated PDDL domain.",
    "6d": "Random mazes with start, goal and the validated solution paths.",
    "9": "Rule usage over the random mazes.",
    "10a": "Rule statistics with each rule removed in turn (sensitivity).",
    "10b": ("Frequency and sensitivity of each rule on one scale (the importance is their sum), and the final "
            "ranking: often-used rules that were not ablated rank first, whatever their importance (the paper keeps "
            "them without a test), then the ablated rules by importance, then the rest."),
    # not a panel of the paper: what the pruning chosen from Fig. 10B's ranking buys
    "10c": ("Before and after pruning (GRAIL's addition to Fig. 10): mean and spread over the tasks of Fast "
            "Downward's translate time, ground actions, search time and plan length, with the full domain (grey) "
            "and the pruned one (blue); when nothing was pruned the two bars measure the same domain twice."),
    "11ad": "Colour maze: the planner before and after inverting black and white, and the learned policy.",
    "11e": "Q-learning: retraining after the inversion costs more than the first training.",
}
# Titles of the tables the stages write; any other small CSV is shown under its file name.
TABLE_TITLES: dict[str, str] = {
    "symbols.csv": "Grounded action symbols (Fig. 5B)",
    "rule_usage.csv": "Rule usage (Fig. 9)",
    "plans.csv": "Fast Downward on the mazes",
    "execution.csv": "Plans driven in simulation",
    "semantic_check.csv": "Semantic check: each action's predicted and observed effect",
    "fig10a_sensitivity.csv": "Sensitivity (Fig. 10A)",
    "fig10b_ranking.csv": "Rule ranking (Fig. 10B)",
}
LLM_METRICS = (("llm_calls", "requests sent"), ("llm_cache_hits", "answers from the response store"),
               ("llm_retries", "retries"), ("llm_errors", "failed requests"),
               ("llm_prompt_tokens", "prompt tokens"), ("llm_completion_tokens", "completion tokens"),
               ("llm_cost_usd", "cost (USD)"))

_TEMPLATE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>GRAIL run {{ name }}</title>
<style>
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1100px; color: #222; padding: 0 1em; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; border-bottom: 1px solid #ddd; padding-bottom: .2em; margin-top: 2em; }
table { border-collapse: collapse; margin: .5em 0 1em; font-size: .85em; }
td, th { border: 1px solid #ddd; padding: .2em .5em; text-align: left; vertical-align: top; }
th { background: #f4f4f4; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
pre { background: #f7f7f7; padding: .8em; overflow-x: auto; font-size: .8em; white-space: pre-wrap; }
.wide { overflow-x: auto; max-width: 100%; } .note { font-size: .9em; color: #333; }
figure { margin: 1em 0 2em; } figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { font-size: .9em; color: #444; } .muted { color: #888; font-size: .85em; }
</style></head>
<body>
<h1>GRAIL run {{ name }}</h1>
<p class="muted">{{ run_dir }} &middot; report written {{ written }}</p>
<p>MLflow: {% if link_href %}<a href="{{ link_href }}">{{ link }}</a>{% else %}{{ link }}{% endif %}</p>
{% if summary %}<h2>Summary</h2><pre>{{ summary }}</pre>{% endif %}

<h2>Configuration</h2>
<table><tr><th>part</th><th>built from</th><th>settings</th></tr>
{% for part, target, settings in config_rows %}<tr><td>{{ part }}</td><td>{{ target }}</td><td>{{ settings }}</td></tr>
{% endfor %}</table>
<details><summary>full resolved config</summary><pre>{{ config_yaml }}</pre></details>

<h2>Figures</h2>
{% for fig in figures %}<figure><img src="data:image/png;base64,{{ fig.data }}" alt="{{ fig.caption }}">
<figcaption><b>{{ fig.label }}</b> {{ fig.caption }} <span class="muted">({{ fig.path }})</span></figcaption></figure>
{% else %}<p class="muted">This run produced no figures.</p>{% endfor %}

<h2>Tables</h2>
{% for t in tables %}<h3>{{ t.title }} <span class="muted">({{ t.path }})</span></h3>
{% if t.note %}<p class="note">{{ t.note }}</p>{% endif %}<div class="wide">{{ t.html | safe }}</div>
{% else %}<p class="muted">This run wrote no tables.</p>{% endfor %}
{% if long_tables %}<p class="muted">Shown in part (the whole table is in the run folder):
{% for path, rows in long_tables %}{{ path }} ({{ rows }} rows){% if not loop.last %}, {% endif %}{% endfor %}</p>{% endif %}
{% if domains %}<h2>PDDL domains</h2>
{% for d in domains %}<h3>{{ d.title }} <span class="muted">({{ d.path }})</span></h3>
{% if d.text %}<pre>{{ d.text }}</pre>{% else %}<p class="note">{{ d.note }}</p>{% endif %}
{% endfor %}{% endif %}

<h2>LLM</h2>
<table>{% for label, value in llm_rows %}<tr><td>{{ label }}</td><td class="num">{{ value }}</td></tr>{% endfor %}</table>

<h2>Timings</h2>
<table><tr><th>stage</th><th>seconds</th></tr>
{% for stage, seconds in timing_rows %}<tr><td>{{ stage }}</td><td class="num">{{ seconds }}</td></tr>{% endfor %}</table>

<h2>All metrics</h2>
<details><summary>{{ metric_rows | length }} metrics</summary><table>
{% for key, value in metric_rows %}<tr><td>{{ key }}</td><td class="num">{{ value }}</td></tr>{% endfor %}</table></details>
</body></html>
"""


def write_report(run_dir: Path, config_yaml: str, metrics: dict[str, float], tracking_link: str,
                 summary: str) -> Path:
    """Write ``<run_dir>/report.html`` from the files already in the run folder; returns its path."""
    run_dir = Path(run_dir)
    env = jinja2.Environment(autoescape=True, undefined=jinja2.StrictUndefined)
    tables, long_tables = _tables(run_dir, config_yaml)
    html = env.from_string(_TEMPLATE).render(
        name=run_dir.name if not run_dir.name.isdigit() else f"{run_dir.parent.name}/{run_dir.name}",
        run_dir=str(run_dir), written=dt.datetime.now().strftime("%Y-%m-%d %H:%M:%S"),
        link=tracking_link, link_href=tracking_link if tracking_link.startswith(("http://", "https://")) else "",
        summary=summary.strip("\n"), config_rows=config_rows(config_yaml), config_yaml=config_yaml,
        figures=_figures(run_dir), tables=tables, long_tables=long_tables, domains=_domains(run_dir),
        llm_rows=[(label, _number(metrics[key])) for key, label in LLM_METRICS if key in metrics],
        timing_rows=[(k[len("time_"):-len("_s")], _number(v)) for k, v in metrics.items()
                     if k.startswith("time_") and k.endswith("_s")],
        metric_rows=[(k, _number(v)) for k, v in sorted(metrics.items())],
    )
    path = run_dir / REPORT_NAME
    tmp = path.with_suffix(".html.tmp")
    tmp.write_text(html, encoding="utf-8")
    tmp.replace(path)  # never a half-written report
    return path


def config_rows(config_yaml: str) -> list[tuple[str, str, str]]:
    """(part, class it is built from, its scalar settings) for each config group; top-level values last."""
    config = OmegaConf.to_container(OmegaConf.create(config_yaml or "{}"), resolve=False)
    rows, scalars = [], []
    for key, value in config.items():
        if isinstance(value, dict):
            target = _class_name(value.get("_target_", ""))
            settings = ", ".join(f"{k}={_setting(v)}" for k, v in value.items() if k != "_target_")
            rows.append((key, target, settings))
        elif value is None:
            rows.append((key, "", "(off)"))
        else:
            scalars.append(f"{key}={_setting(value)}")
    if scalars:
        rows.append(("(top level)", "", ", ".join(scalars)))
    return rows


def _class_name(target: Any) -> str:
    return str(target).rsplit(".", 1)[-1]


def _setting(value: Any, limit: int = 60) -> str:
    """A setting in a few words: a nested group as ``(k=v, ...)`` (its class first), a list as
    ``[a, b]`` cut at ``limit`` characters with the count of the items that did not fit, a long
    float to 6 digits."""
    if isinstance(value, dict):
        head = [_class_name(value["_target_"])] if "_target_" in value else []
        return "(" + ", ".join(head + [f"{k}={_setting(v, limit)}" for k, v in value.items() if k != "_target_"]) + ")"
    if isinstance(value, list):
        shown: list[str] = []
        for item in value:
            text = _setting(item, limit)
            if shown and len(", ".join(shown + [text])) > limit:
                return "[" + ", ".join(shown) + f", … {len(value) - len(shown)} more ({len(value)} in all)]"
            shown.append(text)
        return "[" + ", ".join(shown) + "]"
    if isinstance(value, float) and len(str(value)) > 10:
        return f"{value:.6g}"  # 0.785398, not 0.7853981633974483 (the full config is shown below the table)
    return _short(value, limit)


def figure_label(stem: str) -> tuple[str, str]:
    """(label, caption) of a figure file: ``fig3bd_clustering`` → ("Fig. 3B–D", the paper's caption)."""
    found = _FIGURE_ID.match(stem)
    if not found:
        return stem.replace("_", " "), ""
    panels = found["panels"].upper()
    panels = f"{panels[0]}–{panels[-1]}" if len(panels) > 1 else panels
    figure_id = found["number"] + found["panels"]
    caption = CAPTIONS.get(figure_id, (found["rest"] or "").replace("_", " ").capitalize())
    return f"Fig. {found['number']}{panels}", caption


def _figure_order(path: Path) -> tuple:
    found = _FIGURE_ID.match(path.stem)
    return (0, int(found["number"]), found["panels"], str(path)) if found else (1, 0, "", str(path))


def _figures(run_dir: Path) -> list[dict[str, str]]:
    """Every PNG under the run folder, the paper's figures first in figure order."""
    out = []
    for path in sorted(run_dir.rglob("*.png"), key=lambda p: _figure_order(p.relative_to(run_dir))):
        label, caption = figure_label(path.stem)
        out.append({"label": label, "caption": caption, "path": str(path.relative_to(run_dir)),
                    "data": base64.b64encode(path.read_bytes()).decode("ascii")})
    return out


def _tables(run_dir: Path, config_yaml: str = "") -> tuple[list[dict[str, str]], list[tuple[str, int]]]:
    """The run's CSVs as HTML tables (known ones first), each table once (the analysis keeps its own
    copy of the rule usage); long ones as a snippet."""
    known = list(TABLE_TITLES)
    paths = sorted(run_dir.rglob("*.csv"), key=lambda p: (known.index(p.name) if p.name in known else len(known),
                                                          len(p.relative_to(run_dir).parts), str(p)))
    shown, long_tables, seen = [], [], set()
    for path in paths:
        relative = str(path.relative_to(run_dir))
        content = path.read_bytes()
        if content in seen or (path.name in TABLE_TITLES and path.name in seen):  # e.g. analysis/rule_usage.csv
            continue
        seen.update({content, path.name})
        try:
            frame = pd.read_csv(path)
        except (pd.errors.EmptyDataError, pd.errors.ParserError, UnicodeDecodeError):
            long_tables.append((relative, 0))
            continue
        title = TABLE_TITLES.get(path.name, relative)
        note = frequency_rule(config_yaml, len(frame)) if path.name == "frequency.csv" else ""
        if len(frame) > MAX_TABLE_ROWS:
            long_tables.append((relative, len(frame)))
            # a snippet, as the paper's Fig. 4B shows a few observations with their candidates
            frame, title = frame.head(SNIPPET_ROWS), f"{title}: the first {SNIPPET_ROWS} of {len(frame)} rows"
        html = frame.to_html(index=False, border=0, na_rep="", float_format=lambda v: f"{v:.4g}")
        shown.append({"title": title, "path": relative, "html": html, "note": note})
    return shown, long_tables


def frequency_rule(config_yaml: str, n_rules: int) -> str:
    """How the frequency classes were decided, in words (from the run's own analysis settings)."""
    from grail.analysis.frequency import class_rule

    analysis = (OmegaConf.to_container(OmegaConf.create(config_yaml or "{}"), resolve=False) or {}).get("analysis") or {}
    return "Frequency classes: " + class_rule(analysis.get("often_share"), float(analysis.get("never_share", 0.0)),
                                              n_rules) + "."


def _domains(run_dir: Path) -> list[dict[str, str]]:
    """The run's PDDL domains: the accepted one first (Fig. 6A), then pruned or inverted ones; a
    pruned domain that removed nothing is named as such, not shown again."""
    paths = [p for p in run_dir.rglob("*.pddl") if "domain" in p.name and "attempts" not in str(p)]
    out = []
    for p in sorted(paths, key=lambda p: (len(p.relative_to(run_dir).parts), p.name != "domain.pddl", str(p))):
        text, relative = p.read_text(), str(p.relative_to(run_dir))
        title = "Accepted domain (Fig. 6A)" if relative == "domain.pddl" else relative
        if p.name == "domain_pruned.pddl":
            title = "Pruned domain"
            if text.startswith("; pruned") and "removed nothing" in text.splitlines()[0]:
                out.append({"title": title, "path": relative, "text": "",
                            "note": "Nothing pruned: the objective kept every rule, so it is the accepted domain."})
                continue
        out.append({"title": title, "path": relative, "text": text, "note": ""})
    return out


def _number(value: Any) -> str:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return str(value)
    if not math.isfinite(value):
        return str(value)
    return f"{value:.0f}" if float(value).is_integer() else f"{value:.4g}"


def _short(value: Any, limit: int = 60) -> str:
    text = str(value)
    return text if len(text) <= limit else text[: limit - 1] + "…"
