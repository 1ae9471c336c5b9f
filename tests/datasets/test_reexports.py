"""Tests of surfrec_edu.datasets: the package re-exports every submodule's public names."""

import importlib
import pkgutil

from surfrec_edu import datasets as ds

# Every public submodule (a new one is checked as soon as it exists).
SUBMODULES = sorted(m.name for m in pkgutil.iter_modules(ds.__path__) if not m.name.startswith("_"))


def test_every_name_of_all_resolves_once():
    assert len(ds.__all__) == len(set(ds.__all__))
    for name in ds.__all__:
        assert hasattr(ds, name), f"datasets.__all__ names {name}, which datasets does not define"


def test_every_public_name_of_a_submodule_is_in_all():
    assert {"curves", "surfaces", "perturbations", "fetching", "stanford"} <= set(SUBMODULES)
    defined = set()
    for module_name in SUBMODULES:
        module = importlib.import_module(f"surfrec_edu.datasets.{module_name}")
        for name in module.__all__:
            assert name in ds.__all__, f"datasets.{module_name}.{name} is missing from datasets.__all__"
            assert getattr(ds, name) is getattr(module, name), name
        defined |= set(module.__all__)
    assert set(ds.__all__) == defined, "datasets.__all__ names something no submodule defines"
