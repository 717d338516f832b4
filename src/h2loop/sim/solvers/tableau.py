"""Rosenbrock tableaux in the transformed (KPP) form, validated against their order conditions.

A Rosenbrock method (Hairer & Wanner, *Solving ODEs II*, §IV.7) with coefficients ``α_ij``, ``γ_ij``
(``γ_ii = γ``) and weights ``b_i`` reads ``(I − hγJ) k_i = h f(x + Σ_j α_ij k_j) + hJ Σ_{j<i} γ_ij k_j``,
``x_new = x + Σ b_i k_i``. The transformed form used by KPP and by :mod:`h2loop.sim.block_rosenbrock`, with
``Γ = (γ_ij)``, ``M = I/(hγ) − J`` and unknowns ``K = Γ⁻¹ k``::

    M K_i = f(t + α_i h, x + Σ_j a_ij K_j) + Σ_j (c_ij / h) K_j + γ_i h ∂f/∂t
    x_new = x + Σ m_i K_i,    err = Σ e_i K_i

with ``A = αΓ⁻¹``, ``C = diag(1/γ) − Γ⁻¹``, ``m = bΓ⁻¹``, ``e = (b − b̂)Γ⁻¹`` (``b̂`` the embedded weights),
``α_i = Σ_j α_ij`` and ``γ_i = Σ_j γ_ij``. :meth:`RosenbrockTableau.residuals` maps the transformed
coefficients back and evaluates the order conditions up to order 3 (HW IV, Table 7.1, ``β_ij = α_ij + γ_ij``,
``β'_i = Σ_{j<i} β_ij``):

=====  ==============================================
order  condition
=====  ==============================================
1      ``Σ b_i = 1``
2      ``Σ b_i β'_i = 1/2 − γ``
3      ``Σ b_i α_i² = 1/3``, ``Σ b_i β_ij β'_j = 1/6 − γ + γ²``
=====  ==============================================
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ...core.errors import ParameterError

__all__ = ["RosenbrockTableau", "ROS3_TABLEAU", "ROS34PW2_TABLEAU"]


@dataclasses.dataclass(frozen=True)
class RosenbrockTableau:
    """Coefficients of an s-stage Rosenbrock method with an embedded pair, in the transformed form.

    Parameters
    ----------
    name : str
    gamma : float
        Diagonal ``γ``.
    a, c : tuple of tuples
        Strictly lower-triangular ``A`` and ``C`` (row ``i`` holds ``i`` entries).
    m, e : tuple of float
        Solution weights and error weights.
    alpha, gammas : tuple of float
        Stage times ``α_i`` and the ``∂f/∂t`` weights ``γ_i``.
    order : int
        Order of ``m``; the embedded solution has order ``order − 1``.

    The order conditions are checked on construction (to 1e-12): a mistyped digit raises ``ParameterError``.
    """

    name: str
    gamma: float
    a: tuple
    c: tuple
    m: tuple
    e: tuple
    alpha: tuple
    gammas: tuple
    order: int

    def __post_init__(self):
        worst = max(abs(r) for r in self.residuals().values())
        if not worst < 1e-12:
            raise ParameterError(f"tableau {self.name}", f"order-condition residual {worst:.3g}", "< 1e-12")

    @property
    def stages(self) -> int:
        return len(self.m)

    def new_f(self, i: int) -> bool:
        """Whether stage ``i`` needs its own right-hand side (else it reuses stage ``i − 1``'s point)."""
        return i == 0 or tuple(self.a[i]) != tuple(self.a[i - 1]) + (0.0,) * (i - len(self.a[i - 1]))

    def classical(self):
        """``(alpha, Gamma, b, b_hat)``: the untransformed coefficients (HW IV.7.4)."""
        s = self.stages
        A, C = np.zeros((s, s)), np.zeros((s, s))
        for i in range(s):
            A[i, :i], C[i, :i] = self.a[i], self.c[i]
        Ginv = np.diag(np.full(s, 1.0 / self.gamma)) - C
        G = np.linalg.inv(Ginv)
        return A @ G, G, np.asarray(self.m) @ G, (np.asarray(self.m) - np.asarray(self.e)) @ G

    @classmethod
    def from_classical(cls, name, alpha, Gamma, b, b_hat, order):
        """The tableau from the untransformed ``α`` (strictly lower), ``Γ`` (lower, diagonal γ), ``b``, ``b̂``."""
        alpha, G = np.asarray(alpha, float), np.asarray(Gamma, float)
        Ginv = np.linalg.inv(G)
        A = alpha @ Ginv
        C = np.diag(1.0 / np.diag(G)) - Ginv
        m = np.asarray(b, float) @ Ginv
        e = (np.asarray(b, float) - np.asarray(b_hat, float)) @ Ginv
        s = len(b)
        rows = lambda M: tuple(tuple(float(v) for v in M[i, :i]) for i in range(s))  # noqa: E731
        return cls(name, float(G[0, 0]), rows(A), rows(C), tuple(m.tolist()), tuple(e.tolist()),
                   tuple(alpha.sum(axis=1).tolist()), tuple(G.sum(axis=1).tolist()), order)

    def dense(self):
        """``(A, C, m, e, alpha, gammas)`` as numpy arrays (``A``, ``C`` of shape (s, s), zero on and above the
        diagonal), for a stage loop."""
        s = self.stages
        A, C = np.zeros((s, s)), np.zeros((s, s))
        for i in range(s):
            A[i, :i], C[i, :i] = self.a[i], self.c[i]
        return A, C, np.asarray(self.m), np.asarray(self.e), np.asarray(self.alpha), np.asarray(self.gammas)

    def residuals(self) -> dict:
        """Residual of each order condition of ``b`` (up to :attr:`order`) and ``b̂`` (up to order − 1)."""
        alpha, G, b, bh = self.classical()
        g = self.gamma
        beta = alpha + G - np.diag(np.diag(G))
        bp = beta.sum(axis=1)
        ai = alpha.sum(axis=1)
        conds = {
            1: lambda w: w.sum() - 1.0,
            2: lambda w: w @ bp - (0.5 - g),
            3: lambda w: (w @ ai**2 - 1.0 / 3.0, w @ beta @ bp - (1.0 / 6.0 - g + g * g)),
        }
        out = {"alpha_i = sum_j alpha_ij": float(np.max(np.abs(ai - np.asarray(self.alpha)))),
               "gamma_i = sum_j gamma_ij": float(np.max(np.abs(G.sum(axis=1) - np.asarray(self.gammas))))}
        for label, w, order in (("b", b, self.order), ("b_hat", bh, self.order - 1)):
            for k in range(1, order + 1):
                for j, r in enumerate(np.atleast_1d(conds[k](w))):
                    out[f"{label} order {k}.{j + 1}"] = float(r)
        return out


_G = 0.43586652150845899941601945119356
ROS3_TABLEAU = RosenbrockTableau(
    name="ROS3",
    gamma=_G,
    a=((), (1.0,), (1.0, 0.0)),
    c=((), (-0.10156171083877702091975600115545e1,),
       (0.40759956452537699824805835358067e1, 0.92076794298330791242156818474003e1)),
    m=(1.0, 0.61697947043828245592553615689730e1, -0.42772256543218573326238373806514),
    e=(0.5, -0.29079558716805469821718236208017e1, 0.22354069897811569627360909276199),
    alpha=(0.0, _G, _G),
    gammas=(_G, 0.24291996454816804366592249683314, 0.21851380027664058511513169485832e1),
    order=3,
)
"""ROS3 of Sandu et al. (1997), Atmos. Environ. 31, 3459 (KPP ``Ros3``): 3 stages, order 3 (embedded 2),
L-stable; stage 3 reuses the right-hand side of stage 2."""


_g = 4.3586652150845900e-01
ROS34PW2_TABLEAU = RosenbrockTableau.from_classical(
    "ROS34PW2",
    alpha=[[0, 0, 0, 0],
           [8.7173304301691801e-01, 0, 0, 0],
           [8.4457060015369423e-01, -1.1299064236484185e-01, 0, 0],
           [0, 0, 1.0, 0]],
    Gamma=[[_g, 0, 0, 0],
           [-8.7173304301691801e-01, _g, 0, 0],
           [-9.0338057013044082e-01, 5.4180672388095326e-02, _g, 0],
           [2.4212380706095346e-01, -1.2232505839045147e+00, 5.4526025533510214e-01, _g]],
    b=[2.4212380706095346e-01, -1.2232505839045147e+00, 1.5452602553351020e+00, _g],
    b_hat=[3.7810903145819369e-01, -9.6042292212423178e-02, 0.5, 2.1793326075422950e-01],
    order=3,
)
"""ROS34PW2 of Rang & Angermann (2005), BIT Numer. Math. 45, 761: a Rosenbrock-W method, 4 stages, order 3
(embedded 2), L-stable and stiffly accurate; its order holds with an approximate Jacobian ``W`` (a W-method),
so ``W`` and its factorisation may be kept over many steps."""
