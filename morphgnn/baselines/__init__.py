"""Baselines of the MI-HGNN paper: the MLP (GRF), the CNN of Lin et al. (contact; also CNN-aug,
the same network trained on mirrored data), the C2-equivariant ECNN of MorphoSymm, and the
model-based floating-base dynamics (FBD) estimate of the ground reaction forces."""

from __future__ import annotations

from .cnn import CNN, contact_state_index, state_marginals, state_permutation, state_predictions
from .ecnn import ECNN, C2Conv1d, C2Linear
from .fbd import FloatingBaseDynamics
from .mlp import MLP

__all__ = [
    "MLP",
    "CNN",
    "ECNN",
    "C2Conv1d",
    "C2Linear",
    "FloatingBaseDynamics",
    "contact_state_index",
    "state_marginals",
    "state_predictions",
    "state_permutation",
]
