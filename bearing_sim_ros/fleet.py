# Copyright 2026 The bearing_sim_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Which bearings a fleet file lists (no rclpy).

A fleet is described by an ordinary ROS parameter file: one entry per bearing, keyed by the
node's fully qualified name, with its overrides on top of the defaults (``/**`` entries apply
to every node, as everywhere in ROS)::

    /**:
      ros__parameters: {batch_size: 1200}
    /plant/line1/pump1/bearing_sim:
      ros__parameters: {defect.location: outer}
    /plant/line1/pump2/bearing_sim:
      ros__parameters: {}

``bearing_fleet`` hosts one ``bearing_sim`` node per ``/<namespace>/bearing_sim`` entry and
``analyzer_fleet`` one ``envelope_analyzer`` per ``/<namespace>/envelope_analyzer`` entry (or,
if the file has none, one per bearing): rcl itself applies each entry to its node, so a fleet
file is also a valid ``--params-file`` for the single-bearing executables. The nested form
(``plant: line1: pump1: bearing_sim: ros__parameters:``) is read the same way.
"""

from __future__ import annotations

from collections.abc import Iterable
import re

from .interface.yamlfile import YamlFileError, load_yaml

NAME = re.compile(r'[A-Za-z_][A-Za-z0-9_]*\Z')
"""One token of a ROS name (rcl's rule: no empty token, no leading digit, no wildcard)."""


class FleetFileError(ValueError):
    """A fleet file that lists no usable bearing; the text is one line naming the file."""


def _entries(doc: object, prefix: tuple[str, ...] = ()) -> Iterable[tuple[str, ...]]:
    """Yield the node names (as tokens) of the ``ros__parameters`` entries of ``doc``."""
    if not isinstance(doc, dict):
        return
    for key, value in doc.items():
        if key == 'ros__parameters':
            yield prefix
            continue
        tokens = tuple(t for t in str(key).split('/') if t)
        yield from _entries(value, prefix + tokens)


def fleet_namespaces(path: str, node_name: str) -> list[str]:
    """Return the namespaces of the ``/<namespace>/<node_name>`` entries of a parameter file.

    Parameters
    ----------
    path : str
        A ROS parameter file (YAML).
    node_name : str
        ``bearing_sim`` or ``envelope_analyzer``.

    Returns
    -------
    list of str
        Absolute namespaces (``/plant/line1/pump1``), in the file's order; entries with
        wildcards (``/**``, ``/line*/bearing_sim``) set parameters but name no bearing.

    Raises
    ------
    FleetFileError
        The file cannot be read, is not YAML, gives a key twice (naming its line: PyYAML
        would keep the last), or an entry names a bearing twice, at the root
        (``/bearing_sim``: a fleet's bearings each need their own namespace) or in a namespace
        ROS does not allow (``/1a/bearing_sim``).
    """
    try:
        with open(path, encoding='utf-8') as fh:
            doc = load_yaml(fh)
    except (OSError, UnicodeDecodeError) as err:
        raise FleetFileError(f'{path}: cannot read the fleet file ({err})') from None
    except YamlFileError as err:
        raise FleetFileError(f'{path}: {err}') from None
    found: list[str] = []
    for tokens in _entries(doc):
        if not tokens or tokens[-1] != node_name or any('*' in t for t in tokens):
            continue
        bad = next((t for t in tokens if not NAME.match(t)), None)
        if bad is not None:     # rcl would refuse the file without saying which entry
            raise FleetFileError(f'{path}: entry "/{"/".join(tokens)}": {bad!r} is not a ROS '
                                 'name token (letters, digits and _, not starting with a '
                                 'digit)')
        if len(tokens) == 1:
            raise FleetFileError(f'{path}: entry "/{node_name}" has no namespace; a fleet '
                                 f'needs "/<namespace>/{node_name}" per bearing')
        namespace = '/' + '/'.join(tokens[:-1])
        if namespace in found:
            raise FleetFileError(f'{path}: {namespace}/{node_name} is listed twice')
        found.append(namespace)
    return found


def bearings_of(paths: Iterable[str], node_name: str = 'bearing_sim',
                required: bool = True) -> list[str]:
    """Return the namespaces ``node_name`` entries give in all ``paths``.

    With ``required`` a file set without such an entry is refused (one line); without it the
    list is then empty. No file at all, an unreadable one or a namespace listed twice is
    refused either way.
    """
    paths = list(paths)
    if not paths:
        raise FleetFileError('no fleet file: pass one with --ros-args --params-file FLEET.yaml '
                             f'(an entry "/<namespace>/{node_name}" per bearing)')
    found: list[str] = []
    for path in paths:
        for namespace in fleet_namespaces(path, node_name):
            if namespace in found:
                raise FleetFileError(f'{path}: {namespace}/{node_name} is listed twice')
            found.append(namespace)
    if not found and required:
        raise FleetFileError(f'{", ".join(paths)}: no "/<namespace>/{node_name}" entry, so no '
                             'bearing to run')
    return found
