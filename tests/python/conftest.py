"""Shared fixtures: scenario A and the 4-point square."""

import numpy as np
import pytest

import visual_servoing as vs
from visual_servoing.simulation import scenario_a, square


@pytest.fixture
def scenario():
    cMo, cdMo = scenario_a()
    return square(), cMo, cdMo


def project(P, M):
    """(x, y, Z) of object points P seen from pose M."""
    X = P @ M[:3, :3].T + M[:3, 3]
    return np.column_stack([X[:, :2] / X[:, 2:], X[:, 2]])


@pytest.fixture
def xyz():
    return project


__all__ = ["vs", "project"]
