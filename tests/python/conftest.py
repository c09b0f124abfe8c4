"""Shared fixtures: scenario A and the 4-point square."""

import numpy as np
import pytest

import visual_servoing as vs


@pytest.fixture
def scenario():
    cMo, cdMo = vs.scenario.poses_a()
    return vs.scenario.square(), cMo, cdMo


def project(P, M):
    """(x, y, Z) of object points P seen from pose M."""
    X = P @ M[:3, :3].T + M[:3, 3]
    return np.column_stack([X[:, :2] / X[:, 2:], X[:, 2]])


def only_value_errors(f, *args, **kwargs):
    """Calls ``f``: junk input may raise ``ValueError`` (``VisualServoingError``), nothing else, never a panic."""
    try:
        f(*args, **kwargs)
    except ValueError:
        pass


@pytest.fixture
def xyz():
    return project


__all__ = ["vs", "project", "only_value_errors"]
