"""Untrusted URDF text parsed safely: no DTD, no entities, no network, so it cannot read other files or expand.

Both URDF readers of zrm_pin (the planar arm's :mod:`zrm_pin.model.urdf` and any arm's
:mod:`zrm_pin.multibody.urdf`) take their root element from :func:`urdf_root`. Comments and processing
instructions are dropped. This module imports lxml, so :mod:`zrm_pin.files` does not re-export it (the package
itself imports only the standard library).
"""

from __future__ import annotations

from lxml import etree

from ..errors import UrdfError

__all__ = ["urdf_root"]


def urdf_root(raw: bytes, path: str) -> etree._Element:
    """Return the root ``<robot>`` element of URDF bytes, parsed safely.

    Raises:
        UrdfError: A DOCTYPE or entities, XML that is not well-formed, or a root that is not ``<robot>``.
    """
    parser = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False,
                             dtd_validation=False, huge_tree=False, remove_comments=True, remove_pis=True)
    if b"<!DOCTYPE" in raw or b"<!ENTITY" in raw:
        raise UrdfError(path, f"{path} declares a DOCTYPE or entities; remove them (URDF needs none)")
    try:
        root = etree.fromstring(raw, parser)
    except etree.XMLSyntaxError as exc:
        reason = " ".join(str(exc).split())
        raise UrdfError(path, f"{path} is not well-formed XML ({reason}); give a URDF file") from None
    if root.tag != "robot":
        tag = str(root.tag)
        raise UrdfError(path, f"{path}: root element is <{tag if len(tag) <= 40 else tag[:40] + '...'}>, not "
                        "<robot>; give a URDF file")
    if root.getroottree().docinfo.doctype or any(isinstance(e, etree._Entity) for e in root.iter()):
        raise UrdfError(path, f"{path} declares a DOCTYPE or entities; remove them (URDF needs none)")
    return root
