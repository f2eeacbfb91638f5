import pytest

import dem


@pytest.fixture(scope="session")
def zhang():
    return dem.get_material("zhang2011")
