"""The component registry: registration, look-up errors, entry points, broken plugins."""

from __future__ import annotations

import pytest

from morphgnn.errors import PluginError
from morphgnn.registry import Registry


class FakeDist:
    def __init__(self, name):
        self.name = name


class FakeEntryPoint:
    def __init__(self, name, value, dist, target=None, error=None):
        self.name, self.value, self.dist = name, value, FakeDist(dist)
        self._target, self._error = target, error

    def load(self):
        if self._error is not None:
            raise self._error
        return self._target


def registry_with(*eps):
    reg = Registry("widget", "morphgnn.test_widgets")
    reg._entry_points = lambda: list(eps)  # type: ignore[method-assign]
    return reg


def test_register_and_decorator():
    reg = Registry("widget")
    reg.register("a", 1)

    @reg.register("b")
    def b():
        return 2

    assert reg.get("a") == 1 and reg.get("b") is b
    assert reg.names() == ["a", "b"] and "a" in reg and list(reg) == ["a", "b"]


def test_unknown_name_lists_known_and_closest():
    reg = Registry("widget")
    reg.register("mini_cheetah", 1)
    reg.register("a1", 2)
    with pytest.raises(PluginError, match=r"unknown widget 'mini_cheeta' \(closest: mini_cheetah\); known: a1, mini_cheetah"):
        reg.get("mini_cheeta")


def test_entry_points_are_lazy_and_report_provider():
    loaded = []
    ep = FakeEntryPoint("x", "pkg:x", "pkg-dist", target="X")
    ep.load = lambda: loaded.append(1) or "X"  # type: ignore[method-assign]
    reg = registry_with(ep)
    assert reg.names() == ["x"] and loaded == []
    assert reg.get("x") == "X" and reg.provider("x") == "pkg-dist" and loaded == [1]
    reg.get("x")
    assert loaded == [1]


def test_duplicate_names_name_both_distributions():
    reg = registry_with(FakeEntryPoint("x", "a:x", "dist-a", 1), FakeEntryPoint("x", "b:x", "dist-b", 2))
    with pytest.raises(PluginError, match="by dist-a and by dist-b"):
        reg.names()
    reg = registry_with(FakeEntryPoint("x", "a:x", "dist-a", 1))
    reg.register("x", 5, provider="my-code")
    with pytest.raises(PluginError, match="registered twice"):
        reg.names()


def test_broken_plugin_is_reported_and_others_keep_working():
    reg = registry_with(
        FakeEntryPoint("bad", "broken_pkg:thing", "broken-dist", error=ImportError("no module")),
        FakeEntryPoint("good", "ok:thing", "ok-dist", target="fine"),
    )
    with pytest.raises(PluginError, match=r"widget 'bad' from broken-dist failed to load \(broken_pkg:thing\): ImportError"):
        reg.get("bad")
    assert reg.get("good") == "fine"
    with pytest.warns(UserWarning, match="broken-dist"):
        assert reg.load_all() == {"good": "fine"}
    assert "bad" in reg.failures()
