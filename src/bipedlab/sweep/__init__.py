"""Parameter sweeps and Monte Carlo studies over scenarios (``bipedlab sweep``, docs/sweeps.md).

>>> from bipedlab.sweep import load_config
>>> cfg = load_config({"sweep": {"seed": 1, "draws": 2}, "base": {"steps": 3},
...                    "axes": [{"name": "uncertainty", "values": [0.1, 0.5]}]})
>>> cfg.n_runs, cfg.spec(3).settings, cfg.spec(3).draw
(4, {'uncertainty': 0.5}, 1)
"""

from .config import RunSpec, SweepConfig, load_config
from .runner import SweepInterrupted, SweepSummary, run_chunk, run_sweep
from .store import read_results

__all__ = [
    "SweepConfig", "RunSpec", "load_config", "run_sweep", "run_chunk", "SweepSummary", "SweepInterrupted",
    "read_results",
]  # fmt: skip
