"""Observer poles are optional (issue 24, point 7): the documented default, 3 times the
reference model's fastest pole, and a refusal with suggested values when T is too long."""

import control
import numpy as np
import pytest

from adaug.errors import ParameterError
from adaug.modeling import LinearNormalForm
from adaug.synthesis import LinearController, NNSettings, augmented_design
from adaug.synthesis.observer import reduced_observer
from adaug.synthesis.reference_model import ReferenceModel

MODEL = LinearNormalForm.from_transfer_function(control.tf([1.0], [1.0, 0.0, 0.0]))
CTL = LinearController.pole_placement(MODEL, MODEL.C, [-1, -2], [-5, -6])


def test_augmented_design_without_observer_poles_uses_three_times_the_fastest_pole():
    d = augmented_design(MODEL, CTL, nn=NNSettings(n_hidden=3))
    fastest = np.abs(np.linalg.eigvals(d.reference.Abar)).max()
    assert fastest == pytest.approx(6.0)  # separation: {-1, -2} and {-5, -6}
    want = -3 * fastest * np.array([1.0, 1.1])
    assert np.sort(d.observer.requested.real) == pytest.approx(np.sort(want))
    # exp(lambda T) in the z-plane
    assert np.sort(d.observer.eigenvalues.real) == pytest.approx(np.sort(np.exp(want * d.T)))
    assert "3 x the reference model's fastest pole" in d.observer.note


def test_a_long_sample_time_slows_the_default_or_is_refused_with_values():
    ref = ReferenceModel(MODEL, CTL, MODEL.C)
    obs = reduced_observer(ref, T=0.05)  # T |lambda| <= 0.5 caps them at 0.5 / (0.05 1.1)
    assert np.abs(obs.requested).max() == pytest.approx(0.5 / 0.05)
    assert "slowed" in obs.note
    with pytest.raises(ParameterError, match=r"faster than the reference model's fastest pole "
                                             r"\|6\| 1/s.*shorten T to at most.*observer_poles"):
        reduced_observer(ref, T=0.1)
