"""Safe XML parsing for untrusted robot descriptions.

No external entities, no DTD loading, no network access, and no entity expansion at all:
a description that declares a DOCTYPE with entities is rejected before anything is expanded.
"""

from __future__ import annotations

from pathlib import Path

from lxml import etree

from ..errors import DescriptionError

__all__ = ["safe_parser", "parse_xml"]


def safe_parser() -> etree.XMLParser:
    """An lxml parser that never resolves entities, loads DTDs or touches the network."""
    return etree.XMLParser(
        resolve_entities=False,
        no_network=True,
        load_dtd=False,
        dtd_validation=False,
        huge_tree=False,
        remove_comments=True,
        remove_pis=True,
    )


def parse_xml(data: bytes | str, source: str | Path) -> etree._Element:
    """Parse ``data`` (the text of ``source``) safely and return its root element.

    Raises:
        DescriptionError: the XML is malformed or declares a DOCTYPE / entities.
    """
    if isinstance(data, str):
        data = data.encode("utf-8")
    if b"<!doctype" in data[:65536].lower() or b"<!entity" in data.lower():
        raise DescriptionError(
            f"{source}: <!DOCTYPE> and <!ENTITY> declarations are not allowed in a robot "
            "description; remove the DOCTYPE block"
        )
    try:
        tree = etree.ElementTree(etree.fromstring(data, parser=safe_parser()))
    except etree.XMLSyntaxError as exc:
        raise DescriptionError(f"{source}: malformed XML: {exc}; fix the file") from None
    docinfo = tree.docinfo
    if docinfo.internalDTD is not None or docinfo.doctype:
        raise DescriptionError(
            f"{source}: <!DOCTYPE> declarations (and the entities they can define) are not "
            "allowed in a robot description; remove the DOCTYPE block"
        )
    root = tree.getroot()
    for node in root.iter():
        if isinstance(node, etree._Entity):
            raise DescriptionError(
                f"{source}: entity reference &{node.name}; is not allowed; write its value out"
            )
    return root
