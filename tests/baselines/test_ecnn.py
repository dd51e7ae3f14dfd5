"""The C2-equivariant CNN: exact equivariance for any weights, and MorphoSymm's size."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

import morphgnn
from morphgnn.baselines import CNN, ECNN, C2Conv1d, C2Linear
from morphgnn.baselines.ecnn import equivariant_index, hidden_representation
from morphgnn.errors import ModelError
from morphgnn.symmetry import Mirror, SignedPermutation


@pytest.fixture(scope="module")
def mirror():
    return Mirror.from_robot(morphgnn.load_robot("mini_cheetah"))


@pytest.fixture(scope="module")
def ecnn(mirror):
    return ECNN.from_mirror(mirror)


def _randomize(model, seed=0):
    """Weights unlike any initialisation: every free coefficient drawn independently."""
    g = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        for m in model.modules():
            if isinstance(m, (C2Linear, C2Conv1d)):
                fan = m.rep_in.size * math.prod(m.kernel)
                m.weight_coeff.copy_(torch.randn(m.weight_coeff.shape, generator=g) * (2 / fan) ** 0.5)
                m.bias_coeff.copy_(torch.randn(m.bias_coeff.shape, generator=g) * 0.3)
    return model


def test_parameter_count_against_the_paper(ecnn):
    """5,614,716 free parameters; MorphoSymm also stores 54 coefficients of all-zero basis
    vectors (3 sign-flipped input channels x 6 fixed channels x kernel 3), hence 5,614,770."""
    assert sum(p.numel() for p in ecnn.parameters()) == 5_614_716
    assert ecnn.num_coefficients() == 5_614_716
    assert ecnn.num_coefficients(with_zero=True) == 5_614_770
    fixed = [int(m.rep_out.trace) for m in ecnn.modules() if isinstance(m, (C2Linear, C2Conv1d))]
    assert fixed == [6, 8, 18, 22, 400, 114, 4]
    assert (ECNN.input_format, ECNN.output_format) == ("sequence", "state")


def test_mirrored_input_gives_mirrored_output(ecnn):
    model = _randomize(ecnn).eval()
    x = torch.randn(2, 150, 54)
    with torch.no_grad():
        y, gy = model(x), model(model.rep_in.apply(x))
    assert y.abs().max() > 0.1 and (gy - y).abs().max() > 1e-2  # not trivially invariant
    torch.testing.assert_close(gy, model.rep_out.apply(y), atol=1e-5, rtol=1e-5)
    plain = CNN().eval()
    with torch.no_grad():
        assert (plain(model.rep_in.apply(x)) - model.rep_out.apply(plain(x))).abs().max() > 1e-3


def test_gradients_keep_the_weights_equivariant(mirror):
    rep_in = mirror.channel_permutation("imu_acc")
    layer = C2Linear(rep_in, hidden_representation(6, 2))
    loss = layer(torch.randn(5, 3)).pow(2).sum()
    loss.backward()
    assert layer.weight_coeff.grad is not None and layer.weight_coeff.grad.abs().sum() > 0
    with torch.no_grad():
        layer.weight_coeff -= 0.5 * layer.weight_coeff.grad
    w = layer.weight.detach().numpy()
    g_out, g_in = layer.rep_out.matrix(), rep_in.matrix()
    np.testing.assert_allclose(g_out @ w @ g_in.T, w, atol=1e-7)


def test_free_parameters_match_the_character_formula():
    rng = np.random.default_rng(0)
    for _ in range(5):
        d_in, d_out = rng.integers(2, 9, size=2)
        reps = []
        for d in (d_out, d_in):
            perm = rng.permutation(d)
            index = np.arange(d)
            for a, b in zip(perm[0::2], perm[1::2]):
                if rng.random() < 0.6:
                    index[a], index[b] = b, a
            sign = np.where((index == np.arange(d)) & (rng.random(d) < 0.5), -1.0, 1.0)
            reps.append(SignedPermutation(index, sign))
        index, n_free, n_zero = equivariant_index(*reps)
        assert 2 * n_free == d_out * d_in + reps[0].trace * reps[1].trace
        assert index.max() <= 2 * n_free


def test_input_errors(ecnn):
    with pytest.raises(ModelError, match=r"expected input \[B, 150, 54\]"):
        ecnn(torch.randn(2, 100, 54))
    with pytest.raises(ModelError, match="cannot fix"):
        hidden_representation(6, 3)
    with pytest.raises(ModelError, match="odd"):
        C2Conv1d(SignedPermutation.identity(2), SignedPermutation.identity(2), kernel_size=2)
