"""Numerical stability: every case of renderer/diagnostics/stability/ asserts its property.

Each case returns a Result (name, property, measured figure, passed); a failure shows the
figure and the case's first failing inputs. ``scanline stability`` runs the same cases.
Coverage also runs under hypothesis against the float64 top-left reference, and slivers
against the exact (integer) one.
"""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from renderer.diagnostics import stability

from conftest import invoke


def explain(result):
    lines = [f"{result.name}: {result.property}", f"measured: {result.figure}"]
    return "\n".join(lines + [f"  {d}" for d in result.details])


@pytest.mark.parametrize("case", stability.CASES, ids=lambda case: case.__name__)
def test_case(case):
    result = case()
    if not result.passed:
        pytest.fail(explain(result), pytrace=False)


# ----------------------------------------------------------------------- hypothesis

WIDTH, HEIGHT = stability.COVERAGE_SIZE
ON_GRID = st.integers(-16 * 256, (WIDTH + 16) * 256).map(lambda k: k * stability.GRID)
ON_CENTRE = st.integers(-16, WIDTH + 15).map(lambda k: k + 0.5)
ON_CORNER = st.integers(-16, WIDTH + 16).map(float)
COORD = st.one_of(ON_GRID, ON_CENTRE, ON_CORNER)


@st.composite
def triangles(draw):
    """Three vertices on the 1/256 grid (so the float64 reference is exact), often on
    pixel centres or corners, sometimes sharing an x or a y with another vertex, or
    within a few pixels of the first (small triangles)."""
    pts = [[draw(COORD), draw(COORD)] for _ in range(3)]
    near = draw(st.booleans())
    if near:
        for k in (1, 2):
            for a in (0, 1):
                pts[k][a] = pts[0][a] + draw(st.integers(-4 * 256, 4 * 256)) * stability.GRID
    share = draw(st.sampled_from(["none", "x", "y"]))
    if share != "none":
        a = 0 if share == "x" else 1
        pts[1][a] = pts[0][a]
    return np.array(pts)


@settings(max_examples=300, deadline=None)
@given(triangles())
def test_coverage_equals_the_top_left_reference(tri):
    drawn, ref = stability.coverage_check(tri)
    bad = np.argwhere(drawn != ref)
    assert len(bad) == 0, (f"triangle {tri.tolist()}: pixels (row, col) {bad[:5].tolist()} "
                           f"drawn {drawn[tuple(bad[0])]}, reference {ref[tuple(bad[0])]}")


@st.composite
def slivers(draw):
    """A sliver of aspect 1e6 at any position and angle, float64 coordinates."""
    cx = draw(st.floats(2.0, WIDTH - 2.0))
    cy = draw(st.floats(2.0, HEIGHT - 2.0))
    theta = draw(st.floats(0.0, np.pi))
    length = draw(st.floats(5.0, 60.0))
    t = draw(st.floats(-0.5, 0.5))
    side = draw(st.sampled_from([-1.0, 1.0]))
    d = np.array([np.cos(theta), np.sin(theta)])
    n = np.array([-d[1], d[0]])
    c = np.array([cx, cy])
    return np.array([c - 0.5 * length * d, c + 0.5 * length * d,
                     c + t * length * d + side * length / stability.SLIVER_ASPECT * n])


@settings(max_examples=150, deadline=None)
@given(slivers())
def test_slivers_draw_their_exact_cover(tri):
    drawn = next(stability.drawn_alone(tri, [[0, 1, 2]], WIDTH, HEIGHT))
    ref = stability.exact_cover(tri, WIDTH, HEIGHT)
    assert np.array_equal(drawn, ref), (
        f"sliver {tri.tolist()}: drawn {np.argwhere(drawn).tolist()[:5]}, exact cover "
        f"{np.argwhere(ref).tolist()[:5]}")


# ----------------------------------------------------------------------- references


def test_exact_cover_agrees_with_the_float64_reference_on_the_grid():
    rng = np.random.default_rng(0)
    for _ in range(40):
        tri = stability.random_triangle(rng)
        assert np.array_equal(stability.exact_cover(tri, WIDTH, HEIGHT),
                              stability.reference_cover(tri, WIDTH, HEIGHT)), tri.tolist()


def test_reference_top_left_rule_by_hand():
    # A square of two triangles with corners on pixel centres: left and top sides in,
    # right and bottom sides out, the diagonal's centres to exactly one of them.
    a, b, c, d = (2.5, 1.5), (6.5, 1.5), (6.5, 5.5), (2.5, 5.5)
    total = (stability.exact_cover([a, b, c], 10, 8).astype(int)
             + stability.exact_cover([a, c, d], 10, 8).astype(int))
    expect = np.zeros((8, 10), int)
    expect[1:5, 2:6] = 1
    np.testing.assert_array_equal(total, expect)


def test_capture_keeps_the_float_buffer_of_the_render():
    scene = stability._scene({"image": {"width": 24, "height": 16},
                              "objects": [{"primitive": {"type": "sphere"}}]}, "capture")
    c = stability.capture(scene)
    from renderer.raster import resolve
    np.testing.assert_array_equal(resolve.resolve(c.colour, 1), c.image)
    assert c.tris.shape[0] == c.counts["drawn"] > 0


# ----------------------------------------------------------------------- command


def _fake(passed):
    def case():
        return stability.Result("fake case", "a property", "figure 1.5", passed, ("a note",))
    case.__name__ = f"fake_{'pass' if passed else 'fail'}"
    return case


@pytest.mark.parametrize("passed, code", [(True, 0), (False, 1)])
def test_command_prints_the_table_and_exits_by_verdict(monkeypatch, passed, code):
    monkeypatch.setattr(stability, "CASES", (_fake(True), _fake(passed)))
    result = invoke("stability")
    assert result.exit_code == code, result.output
    lines = result.output.splitlines()
    assert lines[0].split() == ["case", "property", "figure", "verdict"]
    assert "fake case" in lines[2] and "figure 1.5" in lines[2] and lines[2].endswith("pass")
    assert lines[3].endswith("pass" if passed else "FAIL")
    assert "a note" in result.output


def test_command_runs_a_real_case_and_selects_by_name():
    result = invoke("stability", "-k", "light_direction_zero")
    assert result.exit_code == 0, result.output
    assert "zero light direction" in result.output and "1 passed, 0 failed" in result.output
    listed = invoke("stability", "--list")
    assert listed.exit_code == 0
    assert len(listed.output.splitlines()) == len(stability.CASES)
    none = invoke("stability", "-k", "no_such_case")
    assert none.exit_code == 2


def test_a_case_that_raises_is_a_failed_row():
    def broken():
        """Breaks."""
        raise ValueError("boom")
    result = stability.run_case(broken)
    assert not result.passed and "ValueError: boom" in result.figure
