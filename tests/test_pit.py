"""Round pits in a race narrower than the contact (``local_defect`` ``shape: pit``,
``bearing_cli/pit.py``): the share of the Hertz load a pit takes out against its closed
forms and a brute-force integral, the kernel's contact force against that share, the
sink against the rims it must stay clear of over the training ranges, and what a pit does
to a run and to its input checks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bearing_cli import pit
from bearing_cli.cli import app
from bearing_cli.geometry import lookup_bearing
from bearing_cli.hertz import contact_semi_axes_m, hertz_constant_exact, race_curvature
from bearing_cli.kernel import new_workspace, rhs
from bearing_cli.layout import (
    CONTACT_OUTER,
    FIRST_BALL_BODY,
    OUTER_RING,
    OUTER_ROWS,
    RACE_PIT_SUPPORT,
    Surface,
    X,
    Y,
)
from bearing_cli.scenario import scenario_from_dict
from bearing_cli.simulation import build_model, simulate
from bearing_cli.surfaces import envelope_spectrum, peak_near

G = lookup_bearing("6205-2RS")


def _brute_share(s, r, a, b, n=2001):
    """``F`` by a midpoint sum of the Hertz pressure over an ``n x n`` grid of the ellipse's
    bounding box (independent of ``pit.removed_share``'s closed-form strips)."""
    x = (np.arange(n) + 0.5) / n * 2 * b - b
    y = (np.arange(n) + 0.5) / n * 2 * a - a
    xx, yy = np.meshgrid(x, y)
    p = np.sqrt(np.maximum(1 - (xx / b) ** 2 - (yy / a) ** 2, 0))
    return (p * (((xx - s) ** 2 + yy**2) < r * r)).sum() / p.sum()


def test_a_pit_covering_the_contact_takes_the_whole_load_and_one_beside_it_none():
    """``F = 1`` when the pit holds the whole ellipse (the strips integrate to ``2 pi / 3``,
    to quadrature rounding), ``0`` when its rim lies beyond the ellipse's end (``s > r +
    b``), and ``F`` is even in ``s``."""
    assert pit.removed_share(0.0, 5.0, 1.0, 0.2) == pytest.approx(1.0, abs=1e-12)
    assert pit.removed_share(0.51, 0.3, 1.0, 0.2) == 0.0
    s = np.linspace(-0.6, 0.6, 7)
    np.testing.assert_allclose(
        pit.removed_share(s, 0.3, 1.0, 0.2), pit.removed_share(-s, 0.3, 1.0, 0.2)
    )


@pytest.mark.parametrize("s, r", [(0.0, 0.46), (0.3, 0.46), (0.0, 0.9), (0.2, 0.25)])
def test_a_thin_contact_loses_the_strip_under_the_pit(s, r):
    """The line-contact limit ``b -> 0``: at the contact's place the pit is the strip
    ``|y| < c = sqrt(r^2 - s^2)`` across it, which carries ``1.5 u - 0.5 u^3`` of the load
    (``u = c / a``, the Hertz line load ``~ 1 - y^2 / a^2``). With ``b = 1e-6 a`` the
    strip's width changes by ``~b^2 / c`` over the ellipse's length: 1e-6 is the
    tolerance."""
    u = min(math.sqrt(r * r - s * s), 1.0)
    assert pit.removed_share(s, r, 1.0, 1e-6) == pytest.approx(1.5 * u - 0.5 * u**3, abs=1e-6)


@pytest.mark.parametrize(
    "s, r, b", [(0.0, 0.05, 0.2), (0.1, 0.05, 0.2), (0.2, 0.3, 0.17), (0.5, 0.46, 0.17)]
)
def test_the_share_matches_a_brute_force_integral(s, r, b):
    """Against a 2001 x 2001 midpoint sum of the pressure over the pit: the sum's own error
    (a grid cell on the pit's rim, ~ 2 / 2001 of the rim's share) is ~1e-4; 3e-4."""
    assert pit.removed_share(s, r, 1.0, b) == pytest.approx(_brute_share(s, r, 1.0, b), abs=3e-4)


def test_a_small_pit_takes_its_area_times_the_local_pressure():
    """A pit far smaller than the contact removes ``pi r^2 p(s) / Q = 1.5 (r^2 / a b)
    sqrt(1 - s^2 / b^2)``; at ``r = 0.1 b`` the pressure's curvature over the pit changes
    it by ``~ (r / b)^2 / 8``, so 2 %."""
    a, b, r = 1.0, 0.2, 0.02
    for s in (0.0, 0.1):
        expected = 1.5 * r * r / (a * b) * math.sqrt(1 - (s / b) ** 2)
        assert pit.removed_share(s, r, a, b) == pytest.approx(expected, rel=0.02)


def test_the_kernels_table_reads_the_share():
    """Bilinear in the table, ``F`` within 0.005 wherever ``r / (r + a) < 0.7`` (a pit
    narrower than 2.3 contact widths: every loaded ball of the training ranges) and 0.03
    up to 0.9 (a pit many times the width of a lightly loaded contact, at its rim); no pit
    (``r = 0``) reads exactly 0."""
    ratio = pit.ellipse_shape(G, Surface.OUTER_RACE)[1]
    table = pit.removed_share_table(ratio)
    n_s, n_r = table.shape[0] - 1, table.shape[1] - 1
    rng = np.random.default_rng(7)
    assert np.all(table[:, 0] == 0.0)
    for top, tol in ((0.7, 0.005), (0.9, 0.03)):
        tau, t = rng.random(3000), rng.random(3000) * top
        r = t / (1 - t)
        exact = pit.removed_share(tau * (r + ratio), r, 1.0, ratio)
        fs, fr = tau * n_s, t * n_r
        i, k = np.minimum(fs.astype(int), n_s - 1), np.minimum(fr.astype(int), n_r - 1)
        fs, fr = fs - i, fr - k
        read = (1 - fr) * ((1 - fs) * table[i, k] + fs * table[i + 1, k]) + fr * (
            (1 - fs) * table[i, k + 1] + fs * table[i + 1, k + 1]
        )
        assert np.abs(read - exact).max() < tol


def _pit_scenario(position_deg, width_mm=0.5334, **extra):
    return scenario_from_dict(
        {
            "bearing": "6205-2RS",
            "operating": {"shaft_speed_hz": 29.95, "radial_load_n": 300.0},
            "sensor": {"sample_rate_hz": 12000.0},
            "simulation": {"duration_s": 0.3, "warmup_s": 0.05},
            "faults": [
                {"kind": "local_defect", "surface": "outer_race", "shape": "pit",
                 "position_deg": position_deg, "width_mm": width_mm, **extra}
            ],
        }
    )  # fmt: skip


@pytest.mark.parametrize("offset_mm", [0.0, 0.15, 0.3])
def test_the_kernel_gives_the_contact_the_pits_share(offset_mm):
    """At the start (the quasi-static state, which knows no faults) the loaded ball 0 sits
    on the load line; with a 0.5334 mm pit centred ``offset`` from its contact, the
    kernel's outer contact force is ``K delta^1.5 (1 - F)`` of the ball's approach (the
    healthy model's force gives ``delta``), within the table's 0.005 of ``F`` (1.3 % of
    ``1 - F`` ~0.4 at the pit's centre); every other ball keeps its force exactly."""
    healthy = build_model(_pit_scenario(0.0, width_mm=0.0))
    y0 = healthy.y0
    lay = healthy.layout
    z = lay.n_balls

    def outer_forces(model):
        work = new_workspace(z)
        rhs(0.0, y0, model.params, np.zeros_like(y0), work)
        return work[CONTACT_OUTER, :z].copy(), work

    q_healthy, _ = outer_forces(healthy)
    bx = y0[lay.pos(FIRST_BALL_BODY, X)] - y0[lay.pos(OUTER_RING, X)]
    by = y0[lay.pos(FIRST_BALL_BODY, Y)] - y0[lay.pos(OUTER_RING, Y)]
    angle = math.atan2(by, bx)
    shift = offset_mm * 1e-3 / G.outer_race_radius_m
    model = build_model(_pit_scenario(math.degrees(angle + shift)))
    q_pit, work = outer_forces(model)
    k = hertz_constant_exact(race_curvature(G, Surface.OUTER_RACE), G.young_modulus_pa, 0.3)
    delta = (q_healthy[0] / k) ** (2 / 3)
    expected = pit.pit_contact_force_n(G, Surface.OUTER_RACE, delta, offset_mm * 1e-3, 0.2667e-3)
    assert q_pit[0] == pytest.approx(expected, rel=0.013)
    assert q_pit[0] < q_healthy[0]
    assert work[OUTER_ROWS + RACE_PIT_SUPPORT, 0] == pytest.approx(q_pit[0] / q_healthy[0])
    np.testing.assert_array_equal(q_pit[1:], q_healthy[1:])


def test_a_ball_sinks_less_into_a_pit_than_onto_a_slots_edges():
    """The 0.021 in (0.5334 mm) CWRU pit under a 150 N ball on the 6205's outer race: the
    ellipse is 1.15 mm across, so the race beside the pit carries the ball, which sinks
    2.1 um, where onto the edges of a slot of the same width it drops 7.5 um
    (``local_defect.defect_drop_m``). Against the line-contact limit (the strip
    ``1.5 u - 0.5 u^3`` with ``u = r / (A sqrt(delta))``, solved on its own): the ellipse's
    length (``b = 0.10 mm`` against ``r = 0.27 mm``) narrows the pit's chord under it by up
    to 8 %, so the sink is a little smaller, within 10 %."""
    from scipy.optimize import brentq

    from bearing_cli.faults.local_defect import defect_drop_m

    curv = race_curvature(G, Surface.OUTER_RACE)
    a, _ = contact_semi_axes_m(curv, 150.0, G.young_modulus_pa, 0.3)
    assert 2 * a * 1e3 == pytest.approx(1.15, abs=0.01)
    r = 0.2667e-3
    sink = pit.pit_sink_m(G, Surface.OUTER_RACE, 150.0, r)
    k = hertz_constant_exact(curv, G.young_modulus_pa, 0.3)
    big_a, _ = pit.ellipse_shape(G, Surface.OUTER_RACE)
    intact = (150.0 / k) ** (2 / 3)

    def line_limit(d):
        u = min(r / (big_a * math.sqrt(d)), 1.0)
        return d**1.5 * (1 - 1.5 * u + 0.5 * u**3) - intact**1.5

    line_sink = brentq(line_limit, intact, 10 * intact) - intact
    assert 0.9 * line_sink < sink < line_sink
    assert sink * 1e6 == pytest.approx(2.1, abs=0.1)
    assert defect_drop_m(G, Surface.OUTER_RACE, 0.5334e-3) * 1e6 == pytest.approx(7.5, abs=0.1)


@pytest.mark.parametrize("race", [Surface.OUTER_RACE, Surface.INNER_RACE])
def test_the_sink_stays_clear_of_the_rims_over_the_training_ranges(race):
    """What the model leaves out must stay out of reach: over the training's pit diameters
    (0.1-0.8 mm) and ball loads (10 N to Stribeck's 5 F_r / Z at 2000 N: 1111 N), the
    ball's sink into the pit stays below the rims' sagitta ``r^2 / (2 R_x)`` in the
    rolling plane, where it would meet the pit's front and back edges."""
    for width_mm in (0.1, 0.3, 0.5334, 0.8):
        r = 0.5e-3 * width_mm
        for load in (10.0, 150.0, 1111.0):
            assert pit.pit_sink_m(G, race, load, r) < pit.rim_sagitta_m(G, race, r)


@pytest.fixture(scope="module")
def runs():
    """0.3 s of the CWRU rig at 12 kHz with a 0.5334 mm outer-race defect at 6 o'clock, as
    a slot and as a pit, noise free."""
    out = {}
    for shape in ("slot", "pit"):
        sc = _pit_scenario(270.0)
        d = sc.model_dump()
        d["faults"][0]["shape"] = shape
        d["sensor"]["noise"] = {"accel_rms_m_s2": 0.0}
        r = simulate(scenario_from_dict(d))
        out[shape] = (r.signals["outer_ring.accel_y"], r.diagnostics.mean_cage_speed_hz)
    return out


def test_a_pit_in_the_load_zone_rings_at_bpfo(runs):
    """The pit's impacts come at Z x the simulated cage speed: the envelope line (2-5.5 kHz
    band) within 1 % of it and 10x over the envelope's median within +-150 Hz, like the
    slot's (0.3 s: 3.3 Hz bins, ~32 impacts)."""
    for shape in ("slot", "pit"):
        x, fc = runs[shape]
        f, env = envelope_spectrum(x, 12000.0, (2000.0, 5500.0))
        bpfo = G.n_balls * fc
        f0, height = peak_near(f, env, bpfo, 3 * f[1])
        assert abs(f0 / bpfo - 1) < 0.01, shape
        assert height > 10 * np.median(env[np.abs(f - bpfo) < 150.0]), shape


def test_a_pit_strikes_softer_than_a_slot_of_its_width(runs):
    """The pit takes out part of the contact where the slot takes all of it, and the ball
    sinks 2-3 times less (above): the record's RMS is several times lower (measured 5x on
    0.5 s; asserted 2x, a margin for the chaotic realisation), and above the healthy
    bearing's (the pit is still seen)."""
    rms = {shape: float(np.std(runs[shape][0])) for shape in runs}
    assert rms["pit"] < 0.5 * rms["slot"]
    healthy = simulate(_pit_scenario(270.0, width_mm=0.0)).signals["outer_ring.accel_y"]
    assert rms["pit"] > 2 * float(np.std(healthy))


@pytest.mark.parametrize(
    "extra, field, words",
    [
        ({"width_mm": 8.0}, "faults.0.width_mm", ["8 mm pit", "7.94 mm ball", "narrower"]),
        ({"surface": "ball", "ball_index": 0}, "faults.0", ["shape: pit is for a race"]),
        ({"depth_um": 50.0}, "faults.0", ["depth_um", "leave depth_um out"]),
    ],
    ids=["wider-than-the-ball", "on-a-ball", "with-a-depth"],
)  # fmt: skip
def test_bad_pits_exit_2_naming_the_field(tmp_path, extra, field, words):
    """A pit the model cannot represent: exit 2, the field named and what is allowed,
    nothing written."""
    import yaml
    from typer.testing import CliRunner

    entry = {"kind": "local_defect", "surface": "outer_race", "shape": "pit", "width_mm": 0.5}
    text = {
        "bearing": "6205-2RS",
        "operating": {"shaft_speed_hz": 29.95, "radial_load_n": 300},
        "simulation": {"duration_s": 0.01},
        "faults": [{**entry, **extra}],
    }
    cfg = tmp_path / "pit.yaml"
    cfg.write_text(yaml.safe_dump(text))
    out = tmp_path / "out.h5"
    result = CliRunner().invoke(app, ["simulate", str(cfg), "-o", str(out)])
    assert result.exit_code == 2, result.output
    message = result.stderr if hasattr(result, "stderr") else result.output
    for word in [field, *words]:
        assert word in message, message
    assert not out.exists()


def test_a_slot_dumps_as_before_pits_existed():
    """``shape`` at its default is left out of the dump, so run ids and seeds of existing
    configs do not change (tests/test_sweep.py pins them); a pit is dumped."""
    assert _pit_scenario(270.0).model_dump()["faults"][0]["shape"] == "pit"
    d = _pit_scenario(270.0).model_dump()
    d["faults"][0].pop("shape")
    assert "shape" not in scenario_from_dict(d).model_dump()["faults"][0]


def test_the_pit_design_is_the_shipped_one_with_pits_for_the_race_faults():
    """``configs/sim2real/domain_pit.yaml`` (evaluation 11's design) is ``domain.yaml``
    with only the race classes' faults changed to pits and their edge radius, which a pit
    does not have, no longer drawn (``null`` removes a key in a domain file); its highest
    draws are scenarios the model accepts."""
    import yaml
    from test_fan_end import REPO, _sim2real

    s2r = _sim2real()
    configs = REPO / "configs" / "sim2real"
    drive = s2r.read_domain(configs / "domain.yaml")
    pits = s2r.read_domain(configs / "domain_pit.yaml")
    for cls in ("inner", "outer"):
        shipped, new = drive["classes"].pop(cls), pits["classes"].pop(cls)
        slot = {k: v for k, v in shipped["faults"][0].items() if k != "edge_radius_mm"}
        assert new["faults"] == [{**slot, "shape": "pit"}]
        assert "faults.0.edge_radius_mm" in shipped["params"]
        shipped["params"].pop("faults.0.edge_radius_mm")
        assert new["params"] == shipped["params"]
    assert pits == drive
    rig = yaml.safe_load((configs / "cwru_rig.yaml").read_text())
    sweep = s2r.class_sweeps(rig, s2r.read_domain(configs / "domain_pit.yaml"))["outer"]
    highest = {k: v for k, v in sweep.items() if k != "sweep"}
    highest["faults"][0]["width_mm"] = sweep["sweep"]["sample"]["params"]["faults.0.width_mm"][
        "high"
    ]
    scenario_from_dict(highest, "the widest pit")
