"""The metric registry: each metric defined once, and everything that names a metric reads it there."""

import ast
import importlib
import io
import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from sdlrun.core.analysis.metrics import ClosedForm, DeviationExtent, InteractionMetrics, deviation_extent
from sdlrun.experiment.docgen import metrics_doc
from sdlrun.metrics import METRIC, UnknownMetric, lookup
from sdlrun.metrics.definitions import ALL, CONSOLE, PATTERNS, TABLE_I, TABLE_II
from sdlrun.metrics.docs import metrics_markdown
from sdlrun.metrics.registry import Kind, Table
from sdlrun.metrics.table import metrics_frame, numeric, parse_bools, parse_list, typed
from sdlrun.reporting.tables import load_reference
from sdlrun.rundir.units import unit_of

ROOT = Path(__file__).resolve().parents[1]


def _string_literals(path: Path) -> list[str]:
    """Every string constant of a module except docstrings (f-string parts included)."""
    tree = ast.parse(path.read_text())
    docs = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)) and node.body:
            first = node.body[0]
            if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant):
                docs.add(id(first.value))
    return [n.value for n in ast.walk(tree) if isinstance(n, ast.Constant) and isinstance(n.value, str)
            and id(n) not in docs]


def test_each_table_ii_name_is_spelled_as_a_literal_in_at_most_two_modules():
    modules = {p: _string_literals(p) for p in (ROOT / "sdlrun").rglob("*.py")}
    for m in TABLE_II:
        word = re.compile(r"(?<![A-Za-z0-9_])" + re.escape(m.name) + r"(?![A-Za-z0-9_])")
        hits = sorted(str(p.relative_to(ROOT)) for p, lits in modules.items() if any(word.search(s) for s in lits))
        assert len(hits) <= 2, f"{m.name} spelled in {hits}"
        assert "sdlrun/metrics/definitions.py" in hits


#: metric names that are also config keys (``seed``: the run's seed in a config and a manifest, the
#: trial's seed in metrics.csv); those spellings name the config, not the metric
CONFIG_KEYS_TOO = {"seed"}


def test_every_registered_metric_is_spelled_as_a_literal_in_at_most_two_modules():
    from sdlrun.experiment.schema import Experiment

    assert CONFIG_KEYS_TOO <= {m.name for m in ALL} & set(Experiment.model_fields)
    modules = {p: set(_string_literals(p)) for p in (ROOT / "sdlrun").rglob("*.py")}
    over = {}
    for m in ALL:
        if m.name in CONFIG_KEYS_TOO:
            continue
        hits = sorted(str(p.relative_to(ROOT)) for p, lits in modules.items() if m.name in lits)
        assert "sdlrun/metrics/definitions.py" in hits, m.name
        if len(hits) > 2:
            over[m.name] = hits
    assert not over, over


def test_literal_counter_sees_a_literal():
    assert "max_deviation_cm" in _string_literals(ROOT / "sdlrun" / "metrics" / "definitions.py")


def test_every_trial_metric_unit_follows_its_name():
    for m in ALL:
        if m.level == "trial":
            assert m.unit == unit_of(m.name), m.name
    for p in PATTERNS:
        assert p.unit == unit_of(p.pattern), p.pattern


def test_table_ii_in_the_paper_order_and_every_paper_figure_has_a_metric():
    ref = load_reference()
    assert [m.name for m in TABLE_II] == list(ref["table2"])
    assert set(ref["table1"]) <= {m.name for m in TABLE_I}
    assert all(m.table is Table.II for m in TABLE_II) and all(m.table is Table.I for m in TABLE_I)
    assert {m.name for m in ALL if m.table is Table.II} == {m.name for m in TABLE_II}  # companions are not rows
    assert {m.name for m in ALL if m.table is Table.I} == {m.name for m in TABLE_I}


def test_every_computing_function_exists():
    for m in list(ALL) + list(PATTERNS):
        module, _, attr = m.computed_by.rpartition(".")
        while module:
            try:
                obj = importlib.import_module(module)
                break
            except ModuleNotFoundError:
                module, _, first = module.rpartition(".")
                attr = f"{first}.{attr}"
        for part in attr.split("."):
            obj = getattr(obj, part)
        assert callable(obj), m.computed_by


def test_typed_results_carry_exactly_registered_names_in_metrics_csv_order():
    for cls in (InteractionMetrics, DeviationExtent):
        for name, value in cls().row().items():
            assert lookup(name).kind is (Kind.TEXT_LIST if isinstance(value, list) else
                                         Kind.TEXT if isinstance(value, str) else Kind.FLOAT), name
    assert list(InteractionMetrics().row())[:4] == [METRIC.force_tracking_rmse_N.name, METRIC.recovery_time_s.name,
                                                    METRIC.settling_time_s.name, METRIC.damping_ratio.name]
    assert set(InteractionMetrics().row()) < set(ClosedForm().__dict__)


def test_lookup_covers_patterns_and_refuses_the_unknown_with_the_file_to_edit():
    assert lookup("force2_azimuth_deg").unit == "deg"
    with pytest.raises(UnknownMetric, match=r"'max_deviaton_cm' is not a defined metric \(add it to "
                                            r"sdlrun/metrics/definitions.py\)"):
        lookup("max_deviaton_cm")
    with pytest.raises(AttributeError, match="no metric named 'max_deviaton_cm'"):
        _ = METRIC.max_deviaton_cm


def test_metrics_frame_refuses_an_undefined_column():
    with pytest.raises(UnknownMetric):
        metrics_frame([{"trial": 0, "seed": 1, "outcome": "ok", "reason": "", "made_up_cm": 1.0}])


def test_metrics_csv_round_trip_keeps_booleans_and_lists():
    rows = [{"trial": 0, "seed": 5, "outcome": "success", "reason": "r", "grasp_success": True,
             "force_warnings": ["a (1 N)", "b"], "plan_solved": True},
            {"trial": 1, "seed": 6, "outcome": "error", "reason": "boom", "grasp_success": False,
             "force_warnings": [], "plan_solved": math.nan}]
    buf = io.StringIO()
    metrics_frame(rows).to_csv(buf, index=False)
    assert "a (1 N); b" in buf.getvalue()
    back = typed(pd.read_csv(io.StringIO(buf.getvalue())))
    assert back.grasp_success.tolist() == [True, False] and str(back.grasp_success.dtype) == "boolean"
    assert back.force_warnings.tolist() == [["a (1 N)", "b"], []]
    assert bool(back.plan_solved.iloc[0]) is True
    assert pd.isna(back.plan_solved.iloc[1])
    assert numeric("plan_solved", back.plan_solved).tolist()[0] == 1.0
    assert math.isnan(numeric("plan_solved", back.plan_solved).tolist()[1])
    assert numeric("reason", back.reason) is None and numeric("trial", back.trial) is None


def test_parse_helpers_on_what_csv_readers_give():
    assert parse_bools(["True", "false", "", None, "1", "x"]).tolist() == [True, False, pd.NA, pd.NA, True, pd.NA]
    assert parse_list(float("nan")) == [] and parse_list("x; y") == ["x", "y"] and parse_list(["z"]) == ["z"]


def test_deviation_extent_against_a_closed_form_path():
    dev = np.zeros((5, 3))
    dev[:, 1] = [0.0, -0.03, -0.04, 0.01, 0.002]  # |Δ| = 0, 3, 4, 1, 0.2 cm
    e = deviation_extent(dev)
    assert e.max_deviation_cm == pytest.approx(4.0) and e.final_deviation_cm == pytest.approx(0.2)
    e2 = deviation_extent(dev, np.array([True, True, False, True, False]))
    assert e2.max_deviation_cm == pytest.approx(3.0) and e2.final_deviation_cm == pytest.approx(1.0)
    assert math.isnan(deviation_extent(dev, np.zeros(5, bool)).max_deviation_cm)


def test_console_metrics_are_defined_once_and_docs_are_generated():
    assert len({m.name for m in CONSOLE}) == len(CONSOLE)
    text = (ROOT / "docs" / "metrics.md").read_text()
    assert text == metrics_doc(text), "run: python -m sdlrun.experiment.docgen"
    table = metrics_markdown()
    assert all(f"`{m.name}`" in table for m in ALL)
