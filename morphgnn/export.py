r"""Export a trained :class:`~morphgnn.models.MIHGNN` to TorchScript or ONNX for deployment.

Both exports run a frozen copy of the network (:class:`FrozenMIHGNN`): the fused weights and the
engine's constant matrices become buffers, the forward takes one tensor per node type
(``graph.types`` order) of shape ``[B, n_t, F_t]`` with any batch size ``B``, and returns
``[B, n_feet, out]``. ONNX needs the optional extras: ``pip install 'morphgnn[onnx]'``.
"""

from __future__ import annotations

import os
import warnings
from typing import Mapping

import torch
from torch import Tensor, nn

from .errors import ModelError

__all__ = ["FrozenMIHGNN", "to_torchscript", "to_onnx", "onnx_session", "example_input"]

_ONNX_HINT = "pip install 'morphgnn[onnx]'"


class FrozenMIHGNN(nn.Module):
    r"""An inference-only copy of an MI-HGNN with its weights fused once.

    Args:
        model (MIHGNN): the trained network.
        plan (str, optional): the engine partition, ``coarse`` (fewest kernels, best for small
            batches) or ``fine`` (fewest FLOPs, best for large batches) (default: ``coarse``).

    Shapes:
        - **input:** one tensor per node type (``graph.types`` order), :math:`(B, n_t, F_t)`
        - **output:** :math:`(B, n_\text{feet}, n_y)`
    """

    def __init__(self, model: nn.Module, plan: str = "coarse") -> None:
        super().__init__()
        from .models.engine import run_batch

        if plan not in ("coarse", "fine"):
            raise ModelError(f"FrozenMIHGNN: plan must be one of coarse, fine, not {plan!r}")
        self._run = run_batch
        self.plan = model.plans[plan]
        self.types = tuple(model.in_channels)
        self.in_channels = dict(model.in_channels)
        self.num_nodes = {t: model.graph.num_nodes_of(t) for t in self.types}
        self.foot_sizes = model.foot_sizes
        self.reorder = model._reorder
        with torch.no_grad():
            enc, layers, dec = model.fused_weights(plan)
        self._shapes = (len(enc), [len(f) for f in layers], len(dec))
        for i, (w, b) in enumerate(enc):
            self._keep(f"enc_{i}", w, b)
        for layer, fused in enumerate(layers):
            for k, (w, b) in enumerate(fused):
                self._keep(f"layer{layer}_{k}", w, b)
        for i, (w, b) in enumerate(dec):
            self._keep(f"dec_{i}", w, b)
        for name in self.plan.tensors:
            self.register_buffer(name, model._buffers[name].clone())
        self.register_buffer("feet_index", model._feet_index.clone())

    def _keep(self, name: str, w: Tensor, b: Tensor) -> None:
        self.register_buffer(f"{name}_weight", w.detach().contiguous().clone())
        self.register_buffer(f"{name}_bias", b.detach().clone())

    def _pair(self, name: str) -> tuple[Tensor, Tensor]:
        return self._buffers[f"{name}_weight"], self._buffers[f"{name}_bias"]

    def forward(self, *xs: Tensor) -> Tensor:
        n_enc, n_layers, n_dec = self._shapes
        enc = [self._pair(f"enc_{i}") for i in range(n_enc)]
        layers = [[self._pair(f"layer{i}_{k}") for k in range(n)] for i, n in enumerate(n_layers)]
        dec = [self._pair(f"dec_{i}") for i in range(n_dec)]
        index = self._buffers["feet_index"] if self.reorder else None
        return self._run(
            list(xs), (enc, layers, dec), self.plan, self._buffers, self.foot_sizes, index
        )


def example_input(model: nn.Module, batch: int = 2) -> dict[str, Tensor]:
    """Random inputs for ``model``: node type -> ``[batch, n_t, F_t]``, on its device and dtype."""
    p = next(model.parameters())
    g = model.graph
    return {
        t: torch.randn(batch, g.num_nodes_of(t), c, device=p.device, dtype=p.dtype)
        for t, c in model.in_channels.items()
    }


def _positional(model: nn.Module, example: Mapping[str, Tensor] | None) -> tuple[Tensor, ...]:
    example = example_input(model) if example is None else example
    return tuple(model.check_input(example))


def to_torchscript(
    model: nn.Module,
    path: str | os.PathLike[str] | None = None,
    example: Mapping[str, Tensor] | None = None,
    plan: str = "coarse",
) -> torch.jit.ScriptModule:
    """Trace ``model`` (frozen) to TorchScript and save it to ``path`` if given.

    The traced module takes one tensor per node type, in ``graph.types`` order
    (``module(*[x[t] for t in graph.types])``), any batch size.

    Args:
        model (MIHGNN): the network.
        path (str or PathLike, optional): where to save (default: ``None``, not saved).
        example (Mapping[str, Tensor], optional): inputs to trace with (default: random).
        plan (str, optional): engine partition, see :class:`FrozenMIHGNN` (default: ``coarse``).
    """
    frozen = FrozenMIHGNN(model, plan).eval()
    with torch.no_grad(), warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # TorchScript is still supported
        traced = torch.jit.trace(frozen, _positional(model, example), check_trace=False)
    if path is not None:
        traced.save(os.fspath(path))
    return traced


def to_onnx(
    model: nn.Module,
    path: str | os.PathLike[str],
    example: Mapping[str, Tensor] | None = None,
    plan: str = "coarse",
    opset: int = 17,
) -> str:
    """Export ``model`` to ONNX with a dynamic batch axis; returns the path.

    The graph has one named input per node type (the type's name, ``[batch, n_t, F_t]``) and
    one output ``y`` (``[batch, n_feet, out]``); run it with
    ``session.run(None, {t: x[t].numpy() for t in graph.types})``.

    Args:
        model (MIHGNN): the network.
        path (str or PathLike): the ``.onnx`` file to write.
        example (Mapping[str, Tensor], optional): inputs to trace with (default: random).
        plan (str, optional): engine partition, see :class:`FrozenMIHGNN` (default: ``coarse``).
        opset (int, optional): the ONNX opset (default: ``17``).
    """
    try:
        import onnx  # noqa: F401
    except ImportError:
        raise ModelError(
            f"ONNX export needs the onnx package; install it with {_ONNX_HINT}"
        ) from None
    frozen = FrozenMIHGNN(model, plan).eval()
    names = list(frozen.types)
    axes = {n: {0: "batch"} for n in names} | {"y": {0: "batch"}}
    with torch.no_grad(), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        torch.onnx.export(
            frozen,
            _positional(model, example),
            os.fspath(path),
            input_names=names,
            output_names=["y"],
            dynamic_axes=axes,
            opset_version=opset,
            dynamo=False,
        )
    return os.fspath(path)


def onnx_session(path: str | os.PathLike[str]):
    """An ``onnxruntime.InferenceSession`` on the CPU for an exported model."""
    try:
        import onnxruntime
    except ImportError:
        raise ModelError(
            f"running an ONNX model needs onnxruntime; install it with {_ONNX_HINT}"
        ) from None
    return onnxruntime.InferenceSession(os.fspath(path), providers=["CPUExecutionProvider"])
