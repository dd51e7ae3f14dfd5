"""The contact CNN of Lin et al.: the paper's size, shapes and the contact-state helpers."""

from __future__ import annotations

import pytest
import torch

from morphgnn.baselines import (
    CNN,
    contact_state_index,
    state_marginals,
    state_permutation,
    state_predictions,
)
from morphgnn.errors import ModelError
from morphgnn.symmetry import SignedPermutation


def test_paper_parameter_count_and_shapes():
    model = CNN()
    assert sum(p.numel() for p in model.parameters()) == 10_855_440
    assert model.fc[0].in_features == 4736
    model.eval()
    assert model(torch.randn(2, 150, 54)).shape == (2, 16)
    assert (CNN.input_format, CNN.output_format) == ("sequence", "state")
    with pytest.raises(ModelError, match=r"expected input \[B, 150, 54\]"):
        model(torch.randn(2, 54, 150))


def test_state_index_first_foot_most_significant():
    labels = torch.tensor([[1, 0, 0, 0], [0, 0, 0, 1], [1, 1, 0, 1], [0, 0, 0, 0]])
    assert contact_state_index(labels).tolist() == [8, 1, 13, 0]
    assert contact_state_index(torch.tensor([[1, 0, 1, 0, 0, 1]])).tolist() == [41]  # 6 feet


def test_marginals_and_predictions():
    logits = torch.full((2, 16), -30.0)
    logits[0, 13] = 30.0  # FR, FL, RL in contact
    logits[1, 2], logits[1, 3] = 0.0, 0.0  # RR surely, RL with probability one half
    marg = state_marginals(logits)
    torch.testing.assert_close(marg, torch.tensor([[1.0, 1.0, 0.0, 1.0], [0.0, 0.0, 1.0, 0.5]]))
    assert state_predictions(logits)[0].tolist() == [1, 1, 0, 1]
    assert torch.equal(contact_state_index(state_predictions(logits)), logits.argmax(-1))
    with pytest.raises(ModelError, match="2\\^n_feet"):
        state_marginals(torch.zeros(2, 12))


def test_state_permutation_of_the_sagittal_mirror():
    """Swapping FR<->FL and RR<->RL permutes the 16 states as MorphoSymm's h_out."""
    perm = state_permutation(SignedPermutation((1, 0, 3, 2), (1.0,) * 4))
    assert list(perm.index) == [0, 2, 1, 3, 8, 10, 9, 11, 4, 6, 5, 7, 12, 14, 13, 15]
    assert perm.is_involution() and perm.trace == 4.0
