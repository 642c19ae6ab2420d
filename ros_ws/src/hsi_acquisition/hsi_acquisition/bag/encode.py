"""Serialize plain field dicts (``hsi_acquisition.messages``) to CDR without rclpy.

Builds rosbags message objects from the typestore's field definitions, so offline tools
(simulate-to-bag, importers, tests) write bags the live nodes could have recorded.
"""
from __future__ import annotations

import numpy as np
from rosbags.typesys.store import Typestore

_NAME, _BASE, _ARRAY, _SEQUENCE = 2, 1, 3, 4
_NUMPY = {"float64": np.float64, "float32": np.float32, "uint8": np.uint8, "int8": np.int8,
          "uint16": np.uint16, "int16": np.int16, "uint32": np.uint32, "int32": np.int32,
          "uint64": np.uint64, "int64": np.int64, "bool": np.bool_, "byte": np.uint8,
          "char": np.uint8}


def build(store: Typestore, msgtype: str, fields: dict):
    """A rosbags message object of ``msgtype``; missing fields get zero/empty defaults."""
    cls = store.types[msgtype]
    kwargs = {}
    for name, (nodetype, detail) in store.fielddefs[msgtype][1]:
        value = fields.get(name)
        if nodetype == _NAME:
            kwargs[name] = build(store, detail, value or {})
        elif nodetype == _BASE:
            kind = detail[0]
            if value is None:
                value = "" if kind == "string" else (False if kind == "bool" else 0)
            kwargs[name] = value if kind == "string" else _NUMPY[kind](value).item()
        else:
            (elem_type, elem_detail), _ = detail
            if elem_type == _BASE and elem_detail[0] != "string":
                dtype = _NUMPY[elem_detail[0]]
                if isinstance(value, (bytes, bytearray)):
                    arr = np.frombuffer(value, dtype=np.uint8)
                else:
                    arr = np.asarray([] if value is None else value, dtype=dtype)
                kwargs[name] = arr
            elif elem_type == _BASE:
                kwargs[name] = list(value or [])
            else:
                kwargs[name] = [build(store, elem_detail, v) for v in (value or [])]
    return cls(**kwargs)


def serialize(store: Typestore, msgtype: str, fields: dict) -> bytes:
    return bytes(store.serialize_cdr(build(store, msgtype, fields), msgtype))
