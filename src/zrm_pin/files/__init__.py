"""Files in and out: bounded reads of untrusted input, atomic writes of output, JSON and CSV.

* :mod:`zrm_pin.files.writing`: what may be written (:func:`check_writable`, the one decision), a command's
  outputs checked together (:func:`check_outputs`), files written whole (:func:`write_atomic`) and all or
  nothing (:func:`output_batch`);
* :mod:`zrm_pin.files.folders`: a folder built beside its target and swapped in whole (:func:`atomic_folder`);
* :mod:`zrm_pin.files.interrupts`: signals, held while a write, a rename or a folder swap finishes
  (:func:`interrupt`, :func:`check_interrupt`, :func:`uninterrupted`);
* :mod:`zrm_pin.files.reading`: bounded reads of untrusted input (:func:`read_bounded`);
* :mod:`zrm_pin.files.formats`: JSON and CSV text (:func:`json_text`, :func:`csv_text`).

Every name is importable from :mod:`zrm_pin.files`; the package imports only the standard library.
"""

from __future__ import annotations

from ._common import NAME_MAX, os_reason
from .folders import atomic_folder
from .formats import csv_text, json_text
from .interrupts import check_interrupt, clear_interrupt, interrupt, uninterrupted
from .reading import read_bounded
from .writing import check_outputs, check_writable, output_batch, write_atomic

__all__ = ["NAME_MAX", "atomic_folder", "check_interrupt", "check_outputs", "check_writable", "clear_interrupt",
           "csv_text", "interrupt", "json_text", "os_reason", "output_batch", "read_bounded", "uninterrupted",
           "write_atomic"]
