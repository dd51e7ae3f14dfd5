r"""The :math:`\mathcal{C}_2`-equivariant contact CNN (ECNN) of MorphoSymm, in plain PyTorch.

The group :math:`\mathcal{C}_2 = \{e, g\}` acts on every feature vector by a signed permutation
:math:`\mathbf{G}` (:class:`~morphgnn.symmetry.SignedPermutation`): on the input by the robot's
mirror, on the hidden channels by swapping channel pairs (regular representation) and fixing
the rest (trivial representation), on the output by permuting the contact states. A layer is
equivariant, :math:`f(\mathbf{G}_{in} \mathbf{x}) = \mathbf{G}_{out} f(\mathbf{x})`, iff

.. math::
    \mathbf{W} = \mathbf{G}_{out} \mathbf{W} \mathbf{G}_{in}^\top, \qquad
    W_{ij} = s^{out}_i s^{in}_j \, W_{\pi_{out}(i) \pi_{in}(j)},

so the weights are tied on the orbits of index pairs: each orbit holds one free parameter, and
an entry fixed by the group with sign :math:`-1` is zero. The number of free parameters of a
map is :math:`(d_{out} d_{in} + \operatorname{tr}\mathbf{G}_{out}
\operatorname{tr}\mathbf{G}_{in}) / 2`. The weights are stored as exactly these free
parameters and expanded by one gather, so any value of them (trained or random) is equivariant.
ReLU and max pooling act per channel on hidden channels with signs :math:`+1` and commute with
the group; dropout is the identity at evaluation.

The hidden layout follows MorphoSymm's ``ContactECNN`` (``inv_dims_scale = 1``): layer
:math:`k` of 64, 64, 128, 128, 2048, 512 channels fixes
:math:`\lceil d_k r_k \rceil` channels (rounded up to the parity of :math:`d_k`), with
:math:`r` interpolated linearly in 8 steps from the fraction of fixed input channels to that of
fixed output states.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np
import torch
import torch.nn.functional as F
from torch import Tensor, nn

from ..errors import ModelError
from ..symmetry import Mirror, SignedPermutation
from .cnn import state_permutation
from .mlp import check_sequence

__all__ = ["ECNN", "C2Linear", "C2Conv1d", "equivariant_index", "hidden_representation",
           "MINI_CHEETAH_COLUMNS"]

#: The flat per-step layout of the contact baselines: q, qd, imu_acc, imu_omega, foot_pos,
#: foot_vel (channels; their columns follow the robot's joints and feet).
MINI_CHEETAH_COLUMNS = ("q", "qd", "imu_acc", "imu_omega", "foot_pos", "foot_vel")


def equivariant_index(rep_out: SignedPermutation, rep_in: SignedPermutation
                      ) -> tuple[np.ndarray, int, int]:
    r"""Tie the entries of a :math:`d_{out} \times d_{in}` equivariant matrix to free parameters.

    Returns ``(index, n_free, n_zero)``: entry ``f`` (row-major) of the matrix is
    ``ext[index[f]]`` with ``ext = [theta, -theta, 0]`` and ``theta`` the ``n_free`` free
    parameters; ``n_zero`` counts entries fixed by the group with sign :math:`-1` (always 0).
    """
    d_in = rep_in.size
    po, so = np.asarray(rep_out.index), np.asarray(rep_out.sign)
    pi, si = np.asarray(rep_in.index), np.asarray(rep_in.sign)
    flat = np.arange(rep_out.size * d_in, dtype=np.int64).reshape(rep_out.size, d_in)
    partner = (po[:, None] * d_in + pi[None, :]).ravel()
    negative = ((so[:, None] * si[None, :]) < 0).ravel()
    flat = flat.ravel()
    zero = (partner == flat) & negative
    free = (flat < partner) | ((partner == flat) & ~negative)
    ids = np.cumsum(free) - 1
    n_free = int(free.sum())
    index = np.full(flat.shape, 2 * n_free, dtype=np.int64)
    index[free] = ids[free]
    follow = flat > partner
    index[follow] = ids[partner[follow]] + n_free * negative[follow]
    return index, n_free, int(zero.sum())


class _C2Map(nn.Module):
    """Equivariant weights (and bias) stored as free parameters, ``[out, in, *kernel]``."""

    def __init__(self, rep_in: SignedPermutation, rep_out: SignedPermutation,
                 kernel: tuple[int, ...], bias: bool) -> None:
        super().__init__()
        self.rep_in, self.rep_out, self.kernel = rep_in, rep_out, kernel
        index, n_free, self.num_zero = equivariant_index(rep_out, rep_in)
        self.register_buffer("weight_index", torch.from_numpy(index), persistent=False)
        self.weight_coeff = nn.Parameter(torch.empty(n_free, *kernel))
        self.bias_coeff = None
        if bias:
            b_index, b_free, _ = equivariant_index(rep_out, SignedPermutation.identity(1))
            self.register_buffer("bias_index", torch.from_numpy(b_index), persistent=False)
            self.bias_coeff = nn.Parameter(torch.empty(b_free))
        self.reset_parameters()

    def reset_parameters(self) -> None:
        """Uniform in :math:`\\pm 1/\\sqrt{\\text{fan-in}}`, as PyTorch's own layers."""
        bound = 1.0 / math.sqrt(self.rep_in.size * math.prod(self.kernel))
        nn.init.uniform_(self.weight_coeff, -bound, bound)
        if self.bias_coeff is not None:
            nn.init.uniform_(self.bias_coeff, -bound, bound)

    @staticmethod
    def _expand(coeff: Tensor, index: Tensor) -> Tensor:
        ext = torch.cat([coeff, -coeff, coeff.new_zeros(1, *coeff.shape[1:])])
        return ext.index_select(0, index)

    @property
    def weight(self) -> Tensor:
        w = self._expand(self.weight_coeff, self.weight_index)
        return w.view(self.rep_out.size, self.rep_in.size, *self.kernel)

    @property
    def bias(self) -> Tensor | None:
        return None if self.bias_coeff is None else self._expand(self.bias_coeff, self.bias_index)

    def num_coefficients(self, with_zero: bool = False) -> int:
        """Free parameters (``with_zero``: plus one per zero entry, as MorphoSymm stores them)."""
        zero = self.num_zero * math.prod(self.kernel) if with_zero else 0
        bias = 0 if self.bias_coeff is None else self.bias_coeff.numel()
        return self.weight_coeff.numel() + zero + bias

    def extra_repr(self) -> str:
        return (f"in={self.rep_in.size}, out={self.rep_out.size}, kernel={self.kernel}, "
                f"free={self.num_coefficients()}")


class C2Linear(_C2Map):
    r"""A :math:`\mathcal{C}_2`-equivariant linear layer
    :math:`\mathbf{y} = \mathbf{W}\mathbf{x} + \mathbf{b}` with
    :math:`\mathbf{W} = \mathbf{G}_{out}\mathbf{W}\mathbf{G}_{in}^\top`,
    :math:`\mathbf{b} = \mathbf{G}_{out}\mathbf{b}`.

    Args:
        rep_in (SignedPermutation): the group action on the input.
        rep_out (SignedPermutation): the group action on the output.
        bias (bool, optional): learn an equivariant bias (default: ``True``).

    Shapes:
        - **input:** :math:`(*, d_{in})`
        - **output:** :math:`(*, d_{out})`
    """

    def __init__(self, rep_in: SignedPermutation, rep_out: SignedPermutation,
                 bias: bool = True) -> None:
        super().__init__(rep_in, rep_out, (), bias)

    def forward(self, x: Tensor) -> Tensor:
        return F.linear(x, self.weight, self.bias)


class C2Conv1d(_C2Map):
    r"""A :math:`\mathcal{C}_2`-equivariant 1-D convolution over time (every kernel tap is an
    equivariant channel map), stride 1, same padding.

    Args:
        rep_in (SignedPermutation): the group action on the input channels.
        rep_out (SignedPermutation): the group action on the output channels.
        kernel_size (int, optional): odd kernel length (default: ``3``).
        bias (bool, optional): learn an equivariant bias (default: ``True``).

    Shapes:
        - **input:** :math:`(B, d_{in}, T)`
        - **output:** :math:`(B, d_{out}, T)`
    """

    def __init__(self, rep_in: SignedPermutation, rep_out: SignedPermutation,
                 kernel_size: int = 3, bias: bool = True) -> None:
        if kernel_size % 2 != 1:
            raise ModelError(f"C2Conv1d: kernel_size must be odd for same padding, found "
                             f"{kernel_size}")
        super().__init__(rep_in, rep_out, (kernel_size,), bias)

    def forward(self, x: Tensor) -> Tensor:
        return F.conv1d(x, self.weight, self.bias, padding=self.kernel[0] // 2)


def hidden_representation(size: int, fixed: int) -> SignedPermutation:
    """``fixed`` channels fixed by the group, then ``(size - fixed) / 2`` swapped pairs."""
    if not 0 <= fixed <= size or (size - fixed) % 2:
        raise ModelError(f"a hidden representation of {size} channels cannot fix {fixed} of them "
                         "(the rest must form pairs)")
    index = list(range(fixed))
    for a in range(fixed, size, 2):
        index += [a + 1, a]
    return SignedPermutation(index, (1.0,) * size)


def _num_fixed(rep: SignedPermutation) -> int:
    return sum(1 for i, (j, s) in enumerate(zip(rep.index, rep.sign)) if i == j and s > 0)


def _fixed_for(size: int, ratio: float) -> int:
    n = min(math.ceil(size * ratio), size)
    return n + (size - n) % 2


def _tile(rep: SignedPermutation, steps: int) -> SignedPermutation:
    """The action on ``steps`` time-major copies of a feature vector."""
    d = rep.size
    return SignedPermutation([t * d + i for t in range(steps) for i in rep.index],
                             rep.sign * steps)


class ECNN(nn.Module):
    r"""The :math:`\mathcal{C}_2`-equivariant contact CNN (MorphoSymm's ``ContactECNN``).

    Same layout as :class:`~morphgnn.baselines.CNN`: two blocks of two equivariant
    convolutions (kernel 3, ReLU), dropout and max pooling by 2, then equivariant linear layers
    to 2048, 512 and the state logits.

    .. math::
        f(\mathbf{X}\mathbf{G}_{in}^\top) = f(\mathbf{X})\,\mathbf{G}_{out}^\top

    Args:
        rep_in (SignedPermutation): the mirror on one step's channels.
        rep_out (SignedPermutation): the mirror on the outputs (the contact states).
        history (int, optional): steps per window :math:`H`, at least 4 (default: ``150``).
        dropout (float, optional): dropout probability (default: ``0.5``).
        inv_dims_scale (float, optional): scales the fraction of group-fixed hidden channels;
            ``1`` is MorphoSymm's contact configuration, ``0`` makes every hidden layer a sum
            of regular representations (default: ``1.0``).

    Shapes:
        - **input:** :math:`(B, H, C)`
        - **output:** :math:`(B, 2^n)` state logits
    """

    input_format = "sequence"
    output_format = "state"

    def __init__(self, rep_in: SignedPermutation, rep_out: SignedPermutation,
                 history: int = 150, dropout: float = 0.5, inv_dims_scale: float = 1.0) -> None:
        super().__init__()
        if history < 4:
            raise ModelError(f"ECNN: history must be at least 4, found {history}")
        if not (rep_in.is_involution() and rep_out.is_involution()):
            raise ModelError("ECNN: rep_in and rep_out must be involutions (a C2 action)")
        self.rep_in, self.rep_out, self.history = rep_in, rep_out, history
        self.in_channels, self.out_channels = rep_in.size, rep_out.size
        ratios = np.linspace(_num_fixed(rep_in) / rep_in.size,
                             _num_fixed(rep_out) / rep_out.size, 8) * inv_dims_scale
        sizes = (64, 64, 128, 128, 2048, 512)
        reps = [hidden_representation(d, _fixed_for(d, r)) for d, r in zip(sizes, ratios[1:7])]
        self.block1 = nn.Sequential(
            C2Conv1d(rep_in, reps[0]), nn.ReLU(), C2Conv1d(reps[0], reps[1]), nn.ReLU(),
            nn.Dropout(dropout), nn.MaxPool1d(2))
        self.block2 = nn.Sequential(
            C2Conv1d(reps[1], reps[2]), nn.ReLU(), C2Conv1d(reps[2], reps[3]), nn.ReLU(),
            nn.Dropout(dropout), nn.MaxPool1d(2))
        self.fc = nn.Sequential(
            C2Linear(_tile(reps[3], history // 2 // 2), reps[4]), nn.ReLU(), nn.Dropout(dropout),
            C2Linear(reps[4], reps[5]), nn.ReLU(), nn.Dropout(dropout),
            C2Linear(reps[5], rep_out))

    @classmethod
    def from_mirror(cls, mirror: Mirror, columns: Sequence[tuple[str, str]] | None = None,
                    **kwargs: Any) -> ECNN:
        """An ECNN for a robot's mirror and a per-step layout of ``(channel, column)`` pairs.

        ``columns`` defaults to :data:`MINI_CHEETAH_COLUMNS` over the robot's joints and feet
        (54 channels for a quadruped); the output is the :math:`2^{n}` contact states.
        """
        if columns is None:
            columns = [(ch, c) for ch in MINI_CHEETAH_COLUMNS for c in mirror.columns(ch)]
        return cls(mirror.permutation(columns), state_permutation(mirror.foot_permutation),
                   **kwargs)

    @classmethod
    def from_robot(cls, robot: Any, columns: Sequence[tuple[str, str]] | None = None,
                   **kwargs: Any) -> ECNN:
        """:meth:`from_mirror` with the mirror of ``robot`` (:meth:`Mirror.from_robot`)."""
        return cls.from_mirror(Mirror.from_robot(robot), columns, **kwargs)

    def forward(self, x: Tensor) -> Tensor:
        check_sequence(self, x, self.in_channels, self.history)
        h = self.block2(self.block1(x.transpose(1, 2)))
        return self.fc(h.transpose(1, 2).flatten(1))  # time-major, as the tiled action

    def num_coefficients(self, with_zero: bool = False) -> int:
        """Free parameters; ``with_zero`` adds one per zero weight entry, which is how
        MorphoSymm's basis stores them (its published count)."""
        return sum(m.num_coefficients(with_zero) for m in self.modules()
                   if isinstance(m, _C2Map))
