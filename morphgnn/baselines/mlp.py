r"""The MLP baseline of the GRF experiment (MI-HGNN, section IV-B; An et al. 2023).

The window of :math:`H` steps of :math:`C` channels is flattened time-major and passed through
:math:`L` linear layers with ReLU between them:

.. math::
    \mathbf{h}_0 = \mathrm{vec}(\mathbf{X}) \in \mathbb{R}^{HC}, \qquad
    \mathbf{h}_{l} = \mathrm{ReLU}(\mathbf{W}_l \mathbf{h}_{l-1} + \mathbf{b}_l), \qquad
    \mathbf{y} = \mathbf{W}_L \mathbf{h}_{L-1} + \mathbf{b}_L

The paper's configuration (A1, :math:`H = 150`, :math:`C = 42`, hidden 200, 10 layers, 4
outputs) has 1,582,604 parameters.
"""

from __future__ import annotations

from torch import Tensor, nn

from ..errors import ModelError

__all__ = ["MLP", "check_sequence"]


def check_sequence(model: nn.Module, x: Tensor, channels: int, history: int) -> None:
    """Raise :class:`ModelError` unless ``x`` is a ``[B, history, channels]`` window batch."""
    if x.dim() != 3 or x.shape[1] != history or x.shape[2] != channels:
        raise ModelError(
            f"{type(model).__name__}: expected input [B, {history}, {channels}] (batch, history, "
            f"channels), found {tuple(x.shape)}; check the model's history and in_channels"
        )


class MLP(nn.Module):
    r"""A fully connected network over a flattened window.

    Args:
        in_channels (int, optional): channels per step :math:`C` (default: ``42``, the A1 GRF
            layout q, qd, tau, imu_acc, imu_omega).
        history (int, optional): steps per window :math:`H` (default: ``150``).
        hidden_channels (int, optional): width of the hidden layers (default: ``200``).
        num_layers (int, optional): number of linear layers :math:`L` (default: ``10``).
        out_channels (int, optional): outputs, one per foot for z-GRF (default: ``4``).

    Shapes:
        - **input:** :math:`(B, H, C)`
        - **output:** :math:`(B, \text{out\_channels})`
    """

    input_format = "sequence"
    output_format = "per_foot"

    def __init__(self, in_channels: int = 42, history: int = 150, hidden_channels: int = 200,
                 num_layers: int = 10, out_channels: int = 4) -> None:
        super().__init__()
        if num_layers < 1 or min(in_channels, history, hidden_channels, out_channels) < 1:
            raise ModelError(f"MLP: sizes must be positive and num_layers >= 1, found "
                             f"in_channels={in_channels}, history={history}, hidden_channels="
                             f"{hidden_channels}, num_layers={num_layers}, out={out_channels}")
        self.in_channels, self.history = in_channels, history
        self.out_channels = out_channels
        sizes = [in_channels * history] + [hidden_channels] * (num_layers - 1) + [out_channels]
        layers: list[nn.Module] = []
        for i, (a, b) in enumerate(zip(sizes[:-1], sizes[1:])):
            layers.append(nn.Linear(a, b))
            if i < num_layers - 1:
                layers.append(nn.ReLU())
        self.net = nn.Sequential(*layers)

    def forward(self, x: Tensor) -> Tensor:
        check_sequence(self, x, self.in_channels, self.history)
        return self.net(x.reshape(x.shape[0], -1))

    def __repr__(self) -> str:
        n = sum(1 for m in self.net if isinstance(m, nn.Linear))
        return (f"MLP(in_channels={self.in_channels}, history={self.history}, layers={n}, "
                f"out_channels={self.out_channels})")
