# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Every analyzer parameter lands on an AnalyzerConfig field (interface.schema.FieldMap)."""

from __future__ import annotations

from collections.abc import Iterator, Mapping
import dataclasses
from dataclasses import dataclass
from typing import Any

import pytest

from bearing_sim_ros.dsp import config
from bearing_sim_ros.dsp.config import ANALYZER_SPECS, CONFIG_FIELDS, NODE_SPECS, AnalyzerConfig
from bearing_sim_ros.interface.schema import Derived, FieldMap


class _Reads(Mapping[str, Any]):
    """A parameter set that notes which names were read."""

    def __init__(self, values: Mapping[str, Any]):
        self.values, self.read = dict(values), set()

    def __getitem__(self, name: str) -> Any:
        self.read.add(name)
        return self.values[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self.values)

    def __len__(self) -> int:
        return len(self.values)


def _all_fields(field_map: FieldMap) -> Iterator[tuple[type, str]]:
    for name, binding in field_map.bindings.items():
        yield field_map.cls, name
        if isinstance(binding, FieldMap):
            yield from _all_fields(binding)


def test_every_analyzer_parameter_lands_on_a_field_and_only_once():
    names = [spec.name for spec in ANALYZER_SPECS]
    assert sorted(CONFIG_FIELDS.parameters) == sorted(names)
    assert len(set(CONFIG_FIELDS.parameters)) == len(CONFIG_FIELDS.parameters)
    assert not {spec.name for spec in NODE_SPECS} & set(CONFIG_FIELDS.parameters)


def test_building_reads_every_analyzer_parameter():
    values = _Reads(config.validate({}))
    CONFIG_FIELDS.build(values)
    assert values.read == {spec.name for spec in ANALYZER_SPECS}


def test_no_field_is_left_without_a_parameter():
    for cls, name in _all_fields(CONFIG_FIELDS):
        assert name in {f.name for f in dataclasses.fields(cls)}
    for field_map in [CONFIG_FIELDS, *(b for b in CONFIG_FIELDS.bindings.values()
                                       if isinstance(b, FieldMap))]:
        init = {f.name for f in dataclasses.fields(field_map.cls) if f.init}
        assert set(field_map.bindings) == init, field_map.cls


def test_the_defaults_build_the_default_config():
    assert AnalyzerConfig.from_params() == AnalyzerConfig()


def test_given_values_land_on_their_fields():
    cfg = AnalyzerConfig.from_params({
        'band.mode': 'fixed', 'band.low_hz': 1000.0, 'band.high_hz': 3000.0,
        'detect.harmonics': 4, 'detect.floor_halfwidth_hz': 20.0, 'alarm.clear_after': 7,
        'ball.warn_db': 7.5, 'race_average.enabled': False, 'level.zone_bc_mm_s': 3.0,
        'bearing.ball_count': 8, 'spectrum.max_hz': 500.0, 'kurtogram.max_level': 4})
    assert cfg.band_mode == 'fixed' and cfg.band == (1000.0, 3000.0)
    assert cfg.detector.harmonics == 4 and cfg.detector.floor_halfwidth_hz == 20.0
    assert cfg.clear_after == 7 and cfg.raise_after == 3
    assert cfg.ball.warn_db == 7.5 and not cfg.race_average.enabled
    assert cfg.zone_boundaries.values[1] == 3.0 and cfg.geometry.ball_count == 8
    assert cfg.spectrum_max_hz == 500.0 and cfg.kurtogram_max_level == 4


@dataclass(frozen=True)
class _Inner:
    gain: float
    name: str = 'x'


@dataclass(frozen=True)
class _Outer:
    rate: int
    inner: _Inner
    pair: tuple[int, int]
    total: float


def test_a_field_map_fills_nested_dataclasses_by_prefix_and_binding():
    field_map = FieldMap(_Outer, fields={
        'inner': FieldMap(_Inner, 'inner.'), 'pair': ('a', 'b'),
        'total': Derived(('a', 'b'), lambda a, b: float(a + b))})
    values = {'rate': 10, 'inner.gain': 2.0, 'inner.name': 'y', 'a': 1, 'b': 2}
    assert field_map.build(values) == _Outer(10, _Inner(2.0, 'y'), (1, 2), 3.0)
    assert field_map.parameters == ('rate', 'inner.gain', 'inner.name', 'a', 'b', 'a', 'b')
    with pytest.raises(KeyError, match='rate'):
        field_map.build({k: v for k, v in values.items() if k != 'rate'})


def test_a_field_map_refuses_what_it_cannot_fill():
    with pytest.raises(ValueError, match='_Inner has no field gian'):
        FieldMap(_Inner, fields={'gian': 'g'})
    with pytest.raises(TypeError, match='not a dataclass'):
        FieldMap(dict)
