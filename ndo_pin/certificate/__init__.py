"""The search behind ``certify``: generalized eigenvalues over a velocity box and a q sample.

Both quantities the certificate reports are suprema of one form,
h(q, q̇) = λ_max(Ṁ(q, q̇) − A, N(q)) over |q̇ᵢ| ≤ dq_maxᵢ and q within the joint limits:

* the threshold scale: A = 0, N = Y₀ + Y₀ᵀ (constant), so h = λ_max((Y₀ + Y₀ᵀ)⁻¹ Ṁ);
* the decay rate: A = Y + Yᵀ, N = M(q), so −h/2 is the rate at (q, q̇).

``box`` evaluates h over the box vertices (Ṁ is linear in q̇ and λ_max of a pencil with a
fixed right-hand side is convex in its left-hand side, so the maximum is at a vertex), and
``search`` samples q, then refines the worst points with the eigenvalue's gradient.
"""

from ndo_pin.certificate.box import VelocityBox
from ndo_pin.certificate.search import SearchResult, maximize, norm_bound, whitened

__all__ = ["SearchResult", "VelocityBox", "maximize", "norm_bound", "whitened"]
