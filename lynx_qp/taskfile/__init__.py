"""Task files (YAML): one scenario a file (robot, start q, dt, duration, reference, weights,
controller, limits, plant; the README's "Task files" lists every key).

schema: the models; references: the reference types and their registry (the controller types'
keys come from lynx_qp.controllers' registry); errors: validation in the file's own words;
build: reading a file and building its scenario. Every error is a TaskFileError whose message
names the file, the key path, the value received and what is allowed.
"""

from __future__ import annotations

from .build import load_task, override_controller, read_task_data
from .errors import path_text, validate
from .references import REFERENCE_TYPES, ReferenceOptions, ReferenceType
from .schema import MAX_STEPS, LimitsModel, TaskFileBase, TaskFileModel, task_file_model

__all__ = [
    "MAX_STEPS",
    "REFERENCE_TYPES",
    "LimitsModel",
    "ReferenceOptions",
    "ReferenceType",
    "TaskFileBase",
    "TaskFileModel",
    "load_task",
    "override_controller",
    "path_text",
    "read_task_data",
    "task_file_model",
    "validate",
]
