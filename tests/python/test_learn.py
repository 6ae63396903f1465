"""invjac.learn_inverse_jacobian on Python callables: a known linear map, diagnostics, errors, threads."""
import numpy as np
import pytest

import invjac

A = np.array([[2.0, -1.0, 0.5], [0.0, 1.0, 1.0], [1.0, 0.0, -2.0], [0.5, 0.5, 0.5], [3.0, 1.0, 0.0]])  # m=5, n=3
B = np.array([1.0, -2.0, 0.0, 4.0, 0.5])


def linear(theta):
    return A @ theta + B


def test_recovers_a_linear_map():
    theta0 = np.array([0.3, -0.2, 1.0])
    r = invjac.learn_inverse_jacobian(linear, theta0, [0.5, 0.5, 0.5], 60, seed=4, heldout_samples=30)
    # J dX = dTheta for every sample with dX = A dTheta: J is a left inverse of A,
    # and the least-squares one (dX has rank 3 < m) is the pseudo-inverse.
    np.testing.assert_allclose(r.J @ A, np.eye(3), atol=1e-10)
    np.testing.assert_allclose(r.J, np.linalg.pinv(A), atol=1e-10)
    np.testing.assert_allclose(r.x0, linear(theta0), atol=1e-12)
    assert r.J.shape == (3, 5) and r.rank == 3
    assert r.singular_values.shape == (5,) and r.singular_values[3] < 1e-9 * r.singular_values[0]
    assert r.train_residual < 1e-10 and r.heldout_residual < 1e-10
    assert np.isfinite(r.condition_number)


def test_deterministic_and_thread_count_independent():
    calls = []

    def f(theta):
        calls.append(1)
        return np.sin(A @ theta)  # non-linear: J depends on the samples

    one = invjac.learn_inverse_jacobian(f, [0, 0, 0], [0.3, 0.3, 0.3], 40, seed=9, keep_samples=True)
    assert len(calls) == 41  # theta0 and the 40 perturbations
    two = invjac.learn_inverse_jacobian(f, [0, 0, 0], [0.3, 0.3, 0.3], 40, seed=9, threads=2)
    np.testing.assert_array_equal(one.J, two.J)
    other = invjac.learn_inverse_jacobian(f, [0, 0, 0], [0.3, 0.3, 0.3], 40, seed=10)
    assert not np.array_equal(one.J, other.J)
    assert one.dTheta.shape == (3, 40) and one.dX.shape == (5, 40)
    assert np.abs(one.dTheta).max() <= 0.3


class Boom(Exception):
    pass


def test_exception_in_callable_propagates():
    count = [0]

    def f(theta):
        count[0] += 1
        if count[0] == 5:
            raise Boom("sample 4 failed")
        return linear(theta)

    with pytest.raises(Boom, match="sample 4 failed"):
        invjac.learn_inverse_jacobian(f, [0, 0, 0], [1, 1, 1], 20)
    assert count[0] == 5  # stopped at the failure
    # From worker threads too, without deadlock.
    with pytest.raises(ZeroDivisionError):
        invjac.learn_inverse_jacobian(lambda t: 1 / 0, [0, 0, 0], [1, 1, 1], 20, threads=2)


def test_bad_callables_and_arguments():
    with pytest.raises(ValueError, match="NaN or Inf"):
        invjac.learn_inverse_jacobian(lambda t: linear(t) if t[0] == 0 else np.full(5, np.nan), [0, 0, 0], [1, 1, 1], 5)
    sizes = iter([5, 5, 4])
    with pytest.raises(ValueError, match="features"):
        invjac.learn_inverse_jacobian(lambda t: np.ones(next(sizes)), [0, 0, 0], [1, 1, 1], 5)
    with pytest.raises(ValueError, match="1-D"):
        invjac.learn_inverse_jacobian(lambda t: np.ones((2, 2)), [0, 0, 0], [1, 1, 1], 5)
    with pytest.raises(ValueError, match="numbers"):
        invjac.learn_inverse_jacobian(lambda t: ["a", "b"], [0, 0, 0], [1, 1, 1], 5)
    with pytest.raises(ValueError, match="half_ranges"):
        invjac.learn_inverse_jacobian(linear, [0, 0, 0], [1, 1], 5)
    with pytest.raises(ValueError, match="N >= 1"):
        invjac.learn_inverse_jacobian(linear, [0, 0, 0], [1, 1, 1], 0)
    with pytest.raises(ValueError, match="callable"):
        invjac.learn_inverse_jacobian(3, [0, 0, 0], [1, 1, 1], 5)
    with pytest.raises(ValueError, match="solver"):
        invjac.learn_inverse_jacobian(linear, [0, 0, 0], [1, 1, 1], 5, solver="qr")
    with pytest.raises(ValueError):
        invjac.learn_inverse_jacobian(linear, [0, np.nan, 0], [1, 1, 1], 5)
