"""Behavior libraries. Importing the package fills the registry: each registered task's library
module (TaskSpec.library) registers its behaviors when imported."""
import importlib

from vglb.tasks import task_names, task_spec

for _task in task_names():
    importlib.import_module(task_spec(_task).library)
