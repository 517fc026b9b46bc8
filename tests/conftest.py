import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"


@pytest.fixture
def data_dir() -> Path:
    """The shared evaluation data, read in place; tests that need it skip without it."""
    if not DATA.is_dir():
        pytest.skip("../shared/data is not available")
    return DATA
