"""The compiled-kernel cache locator (models/jit.py) keys the files of its own package
only. Every FMU bundles its own copy of ``models`` (fmu_src/bundle.py) and registers its
own locator; one that also claimed another copy's files (any path with a ``models``
folder, as it did) would cache that copy's kernels under the wrong package's content
digest, so a change in one FMU's sources would not invalidate them."""
from __future__ import annotations

from pathlib import Path

from models import jit
from models.tether import tether_kernel


def test_the_locator_leaves_another_copys_files_alone(tmp_path):
    foreign = tmp_path / "tethersim_tethercage_0123abcd" / "models" / "tether" / "tether_kernel.py"
    foreign.parent.mkdir(parents=True)
    foreign.write_text("def kernel():\n    return 1.0\n")
    scope: dict = {}
    exec(compile(foreign.read_text(), str(foreign), "exec"), scope)
    assert jit._ContentKeyedCacheLocator.from_function(scope["kernel"], str(foreign)) is None


def test_the_locator_keys_its_own_files_on_the_package_content(monkeypatch, tmp_path):
    monkeypatch.setenv("TETHERSIM_CACHE_DIR", str(tmp_path))
    function = tether_kernel.reframe.py_func
    locator = jit._ContentKeyedCacheLocator.from_function(function, tether_kernel.__file__)
    assert locator is not None
    assert Path(locator.get_cache_path()) == tmp_path / "numba" / f"tether_kernel_{jit._package_digest()}"
