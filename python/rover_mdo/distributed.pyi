from typing import Any, Callable, Optional, Tuple

import numpy as np
import numpy.typing as npt

from ._core import Optimizer, Study

def default_chunk_size(n: int, client: Any) -> int: ...
def evaluate(
    study: Study, x: npt.ArrayLike, client: Any, *, chunk_size: Optional[int] = None, fidelity: Optional[str] = None
) -> Tuple[np.ndarray, np.ndarray]: ...
def minimize(
    study: Study,
    client: Any,
    *,
    seed: Optional[int] = None,
    chunk_size: Optional[int] = None,
    callback: Optional[Callable[[Optimizer], None]] = None,
    optimizer: Optional[Optimizer] = None,
) -> Optimizer: ...
def run_study(
    study: Study,
    client: Any,
    *,
    out: Optional[str] = None,
    chunk_size: Optional[int] = None,
    callback: Optional[Callable[[Optimizer], None]] = None,
    threads: Optional[int] = None,
    resume: bool = False,
    compare: bool = True,
) -> dict[str, Any]: ...
