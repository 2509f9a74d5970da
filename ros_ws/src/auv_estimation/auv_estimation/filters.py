"""The estimator's filter as the configuration chooses it: the inertial EKF (default) or the constant-velocity one."""

from __future__ import annotations

from auv_estimation.ekf import Ekf
from auv_estimation.ekf_config import EkfConfig
from auv_estimation.ins_ekf import InsEkf


def make_filter(config: EkfConfig) -> InsEkf | Ekf:
    """process_model 'ins' -> InsEkf (strapdown, bias states); 'constant_velocity' -> the 12-state Ekf."""
    return InsEkf(config) if config.process_model == "ins" else Ekf(config)
