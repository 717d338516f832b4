"""Tests of h2loop.analysis.interaction: RGA, RGA number, CN, MRI, scaling, Niederlinski, pairings."""

import numpy as np
import pytest

from h2loop.analysis import interaction as ia
from h2loop.core.errors import ParameterError

# Skogestad & Postlethwaite (2005), Multivariable Feedback Control, 2nd ed., distillation column LV
# configuration at steady state (Example 3.6 / eq. 3.45): RGA λ11 = 35.1, σ = 197.2 and 1.391, γ = 141.7.
G_LV = np.array([[87.8, -86.4], [108.2, -109.6]])
# S&P §3.4 (FCC process at steady state, Example 3.11): its RGA, as printed in the book to two decimals.
G_FCC = np.array([[16.8, 30.5, 4.30], [-16.7, 31.0, -1.41], [1.27, 54.1, 5.40]])
RGA_FCC = np.array([[1.50, 0.99, -1.48], [-0.41, 0.97, 0.45], [-0.08, -0.95, 2.03]])
# Reformer reference spec §11: scaled small-signal gains, rows F_H2, F_CO; columns F_E, F_W, T_in, T_F1..3.
G_REF = np.array([[0.8458, 0.1204, -0.0017, -0.0759, 0.0163, -0.0654],
                  [2.3754, -1.2468, -0.0020, -0.1112, 1.5519, 3.1210]])
INPUTS = ("F_E", "F_W", "T_in", "T_F1", "T_F2", "T_F3")


def test_distillation_lv_textbook_values():
    """Oracle: S&P 2005 Example 3.6 (LV column): λ11 = 35.1, σ̄ = 197.2, σ_ = 1.391, γ = 141.7."""
    lam = ia.rga(G_LV)
    assert lam[0, 0] == pytest.approx(35.1, abs=0.05)
    assert lam[0, 1] == pytest.approx(-34.1, abs=0.05)
    sv = ia.singular_values(G_LV)
    assert sv[0] == pytest.approx(197.2, abs=0.05) and sv[1] == pytest.approx(1.391, abs=5e-4)
    assert ia.condition_number(G_LV) == pytest.approx(141.7, abs=0.05)
    assert ia.mri(G_LV) == pytest.approx(1.391, abs=0.0005)


def test_fcc_rga_textbook_values():
    """Oracle: S&P 2005 §3.4 (FCC process) RGA printed to two decimals; rows and columns sum to 1."""
    lam = ia.rga(G_FCC)
    np.testing.assert_allclose(lam, RGA_FCC, atol=0.006)
    np.testing.assert_allclose(lam.sum(axis=0), 1.0, atol=1e-12)
    np.testing.assert_allclose(lam.sum(axis=1), 1.0, atol=1e-12)


def test_two_by_two_closed_forms():
    """Oracle: closed-form 2×2 formulas λ11 = 1/(1 − g12 g21/(g11 g22)), NI = det G/(g11 g22) = 1/λ11."""
    rng = np.random.default_rng(0)
    for G in rng.normal(size=(50, 2, 2)):
        g11, g12, g21, g22 = G.ravel()
        lam11 = 1.0 / (1.0 - g12 * g21 / (g11 * g22))
        lam = ia.rga(G)
        np.testing.assert_allclose(lam, [[lam11, 1 - lam11], [1 - lam11, lam11]], rtol=1e-9, atol=1e-9)
        ni = ia.niederlinski(G)
        assert ni == pytest.approx((g11 * g22 - g12 * g21) / (g11 * g22), rel=1e-9)
        assert ni == pytest.approx(1.0 / lam11, rel=1e-9)
        # the crossed pairing has λ = 1 − λ11 and NI = det G/(g12 g21)
        assert ia.niederlinski(G, pairing=[1, 0]) == pytest.approx(-(g11 * g22 - g12 * g21) / (g12 * g21))
        assert ia.rga_number(G) == pytest.approx(2 * abs(lam11 - 1) + 2 * abs(1 - lam11), rel=1e-9)


def test_reformer_flow_block_spec_values():
    """Oracle: reformer reference spec §11, flow block: λ11 = 0.787, σ = 2.774 and 0.483, CN = 5.74."""
    G = G_REF[:, :2]
    assert ia.rga(G)[0, 0] == pytest.approx(0.787, abs=5e-4)
    np.testing.assert_allclose(ia.singular_values(G), [2.774, 0.483], atol=5e-4)
    assert ia.condition_number(G) == pytest.approx(5.74, abs=5e-3)
    # large-signal (+10 %) block of the same table: λ11 = 0.772, CN = 6.84, MRI = 0.415
    G10 = np.array([[0.8217, 0.1070], [2.5135, -1.1071]])
    assert ia.rga(G10)[0, 0] == pytest.approx(0.772, abs=5e-4)
    assert ia.condition_number(G10) == pytest.approx(6.84, abs=5e-3)
    assert ia.mri(G10) == pytest.approx(0.415, abs=5e-4)


def test_non_square_rga_pseudo_inverse():
    """Oracle: Λ = G ∘ (Gᵀ(GGᵀ)⁻¹)ᵀ for full row rank (S&P §3.4); each row sums to 1, the total to p."""
    rng = np.random.default_rng(1)
    G = rng.normal(size=(2, 6))
    lam = ia.rga(G)
    np.testing.assert_allclose(lam, G * (G.T @ np.linalg.inv(G @ G.T)).T, atol=1e-12)
    np.testing.assert_allclose(lam.sum(axis=1), 1.0, atol=1e-12)
    assert lam.sum() == pytest.approx(2.0)
    # tall (more outputs than inputs): columns sum to 1
    np.testing.assert_allclose(ia.rga(G.T).sum(axis=0), 1.0, atol=1e-12)


def test_rga_over_frequency_against_python_control():
    """Oracle: python-control freqresp of a 2×2 transfer matrix, then the 2×2 closed form at each ω."""
    control = pytest.importorskip("control")
    sys = control.tf([[[2.0], [1.0]], [[1.5], [-1.0]]],
                     [[[10.0, 1.0], [5.0, 1.0]], [[4.0, 1.0], [8.0, 1.0]]])
    w = np.logspace(-3, 1, 30)
    resp = control.frequency_response(sys, w)
    Gw = np.moveaxis(resp.complex, -1, 0)  # (k, 2, 2)
    lam = ia.rga(Gw)
    g11, g12, g21, g22 = Gw[:, 0, 0], Gw[:, 0, 1], Gw[:, 1, 0], Gw[:, 1, 1]
    np.testing.assert_allclose(lam[:, 0, 0], 1 / (1 - g12 * g21 / (g11 * g22)), rtol=1e-10)
    assert np.iscomplexobj(lam)
    # steady state of the same system: dcgain
    np.testing.assert_allclose(ia.rga(control.dcgain(sys))[0, 0], 1 / (1 - 1.0 * 1.5 / (2.0 * -1.0)))
    cn = ia.condition_number(Gw)
    assert cn.shape == (30,) and np.all(cn >= 1)


def test_scaling():
    """Oracle: S&P §1.4, G_s = D_e⁻¹ G D_u; relative scaling by nominal values gives ∂ln y/∂ln u."""
    G = np.array([[2.0, -1.0], [0.5, 4.0]])
    Gs = ia.scale(G, input_scale=[10.0, 2.0], output_scale=[4.0, 0.5])
    np.testing.assert_allclose(Gs, np.diag([1 / 4.0, 1 / 0.5]) @ G @ np.diag([10.0, 2.0]))
    # the RGA is independent of scaling (S&P §3.4 property)
    np.testing.assert_allclose(ia.rga(Gs), ia.rga(G), atol=1e-12)
    with pytest.raises(ParameterError, match="input_scale"):
        ia.scale(G, input_scale=[1.0, 0.0])


def _half_digit(printed: str) -> float:
    """Half a unit of the last digit of a printed number ("0.483" -> 5e-4, "928" -> 0.5)."""
    decimals = len(printed.split(".")[1]) if "." in printed else 0
    return 0.5 * 10.0 ** -decimals


def test_rank_pairings_reformer_thirty_structures():
    """Oracle: reformer spec §11 table of the five seed structures (λ11, CN, MRI) from the §11 gains."""
    rows = ia.rank_pairings(G_REF, INPUTS, ("F_H2", "F_CO"))
    assert len(rows) == 30
    assert [r["rank"] for r in rows] == list(range(1, 31))
    by_inputs = {r["inputs"]: r for r in rows}
    # printed values; each is checked to half a unit of its last printed digit (λ11 to 1.5e-3: the spec's
    # gains are themselves rounded to 4 decimals)
    table = {("F_E", "F_W"): ("0.787", "5.74", "0.483"), ("F_E", "T_F2"): ("1.030", "6.73", "0.435"),
             ("F_W", "T_F2"): ("0.902", "19.1", "0.104"), ("T_in", "T_F2"): ("1.013", "928", "0.0017"),
             ("T_F1", "T_F2"): ("1.016", "20.9", "0.075")}
    for key, (lam11, cn, m) in table.items():
        r = by_inputs[key]
        assert r["lambda11"] == pytest.approx(float(lam11), abs=1.5e-3), key
        # structure 4's T_in column is printed to two significant digits (−0.0017, −0.0020): its CN and MRI
        # from the printed gains carry that 3 % rounding
        rel = 0.02 if key[0] == "T_in" else 0.0
        assert r["condition_number"] == pytest.approx(float(cn), abs=_half_digit(cn), rel=rel), key
        assert r["mri"] == pytest.approx(float(m), abs=_half_digit(m), rel=rel), key
        assert r["pairing"] == (f"F_H2<-{key[0]}", f"F_CO<-{key[1]}")
    # ranking rule: viable first, then ascending CN: among the seed's five structures the order is
    # S1, S2, S3, S5, S4 (spec §11: S1 best, S4 worst); the reversed pairing of the same inputs follows
    rank = {k: by_inputs[k]["rank"] for k in table}
    assert sorted(table, key=rank.get) == [("F_E", "F_W"), ("F_E", "T_F2"), ("F_W", "T_F2"),
                                           ("T_F1", "T_F2"), ("T_in", "T_F2")]
    assert by_inputs[("F_W", "F_E")]["rank"] == rank[("F_E", "F_W")] + 1
    viable = [r["viable"] for r in rows]
    assert viable == sorted(viable, reverse=True)
    cns = [r["condition_number"] for r in rows if r["viable"]]
    assert np.all(np.diff(cns) >= -1e-9 * np.array(cns[1:]))
    # by MRI: descending within the groups
    mris = [r["mri"] for r in ia.rank_pairings(G_REF, by="mri") if r["viable"]]
    assert np.all(np.diff(mris) <= 1e-9 * np.array(mris[1:]))
    # crossed pairing of the flow block has λ = 1 − 0.787 < 1 and is viable; NI = 1/λ11 for 2×2
    crossed = by_inputs[("F_W", "F_E")]
    assert crossed["lambda11"] == pytest.approx(1 - 0.787, abs=5e-4)
    assert crossed["niederlinski"] == pytest.approx(1 / crossed["lambda11"])


def test_rank_pairings_flags_negative_rga_as_not_viable():
    """Oracle: S&P Theorem 10.7 / Niederlinski: for the LV column the crossed pairing has λ = −34.1 < 0."""
    rows = ia.rank_pairings(G_LV)
    assert [r["viable"] for r in rows] == [True, False]
    assert rows[1]["lambda11"] == pytest.approx(-34.07, abs=0.01) and rows[1]["niederlinski"] < 0


def test_finite_difference_gains_power_law():
    """Oracle: analytic relative central difference of y = c·u1^a·u2^b: ((1+h)^a − (1−h)^a)/(2h)."""
    a = np.array([[1.5, -0.5], [2.0, 0.3]])
    c = np.array([3.0, 0.2])

    def y_ss(u):
        return c * np.prod(np.asarray(u)[None, :] ** a, axis=1)

    u0 = np.array([0.8, 650.0])
    h = 0.01
    G = ia.finite_difference_gains(y_ss, u0, h=h)
    np.testing.assert_allclose(G, ((1 + h) ** a - (1 - h) ** a) / (2 * h), rtol=1e-12)
    Gf = ia.finite_difference_gains(y_ss, u0, h=0.1, scheme="forward")
    np.testing.assert_allclose(Gf, ((1.1) ** a - 1) / 0.1, rtol=1e-12)
    # absolute differences of a linear map are exact
    M = np.array([[1.0, 2.0, -3.0], [0.5, 0.0, 4.0]])
    np.testing.assert_allclose(ia.finite_difference_gains(lambda u: M @ u, np.ones(3), h=0.3,
                                                          relative=False), M, atol=1e-12)


def test_bad_input_raises_parameter_error():
    """Oracle: the boundary rule — a ParameterError naming the parameter and the valid range."""
    with pytest.raises(ParameterError, match="G shape"):
        ia.niederlinski(np.ones((2, 3)))
    with pytest.raises(ParameterError, match="finite"):
        ia.rga([[1.0, np.nan], [0.0, 1.0]])
    with pytest.raises(ParameterError, match="pairing"):
        ia.niederlinski(np.eye(2), pairing=[0, 0])
    with pytest.raises(ParameterError, match="by"):
        ia.rank_pairings(G_REF, by="speed")
    with pytest.raises(ParameterError, match="input_names"):
        ia.rank_pairings(G_REF, input_names=["a"])
    with pytest.raises(ParameterError, match="u0"):
        ia.finite_difference_gains(lambda u: u, [1.0, 0.0])
    with pytest.raises(ParameterError, match="converge"):
        ia.finite_difference_gains(lambda u: np.full(2, np.nan), [1.0, 2.0])
    assert ia.condition_number(np.array([[1.0, 2.0], [2.0, 4.0]])) == np.inf
