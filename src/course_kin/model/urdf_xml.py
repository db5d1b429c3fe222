"""A URDF's bytes as XML, read as untrusted: parsed with ``defusedxml`` (no DTD, no entity, no
external reference), the ends tidied as every URDF reader forgives, and real xacro content found
and named with its line (a namespace declared and never used is none).

>>> data = b'''<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">
... <link name="a"/><link name="b"/>
... <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
... <limit lower="${-pi}" upper="1"/></joint></robot>'''
>>> xacro_content(data)
"line 4: an attribute 'lower' holding '${-pi}'"
"""

from __future__ import annotations

from course_kin.model.file_limits import RobotFileError, describe

#: xacro's markers in an attribute or a text: a property ``${...}`` and a substitution ``$(...)``.
XACRO_MARKS = ("${", "$(")


def _fail(path, message):
    raise RobotFileError(path, "", "", message)


class _Found(Exception):
    pass


def _is_xacro(uri: str) -> bool:
    return "xacro" in uri.lower()


def xacro_content(data: bytes) -> str | None:
    """The first xacro content of a well-formed XML file, with its line, or None: an element or
    attribute in a xacro namespace, or ``${...}`` / ``$(...)`` in an attribute or a text. A
    namespace declared and never used (as every file xacro writes has) is not content.

    Call it only on bytes that ``defusedxml`` has accepted (no DTD, no entity).

    >>> ns = b'xmlns:xacro="http://www.ros.org/wiki/xacro"'
    >>> print(xacro_content(b'<robot name="r" ' + ns + b'><link name="a"/></robot>'))
    None
    >>> prop = b'<xacro:property name="l" value="1"/>'
    >>> xacro_content(b'<robot name="r" ' + ns + b'>\\n' + prop + b'</robot>')
    'line 2: an element <xacro:property>'
    >>> xacro_content(b'<robot name="r"><link name="${n}"/></robot>')
    "line 1: an attribute 'name' holding '${n}'"
    """
    from xml.parsers import expat

    data, cut = tidy_ends(data)
    marks, names = _may_hold(data)
    if not (marks or names):
        return None
    parser = expat.ParserCreate(namespace_separator="}")

    def start(name, attributes):
        uri = name.rpartition("}")[0]
        if uri and _is_xacro(uri):
            raise _Found(f"an element <xacro:{name.rpartition('}')[2]}>")
        for key, value in attributes.items():
            local = key.rpartition("}")[2]
            if "}" in key and _is_xacro(key.rpartition("}")[0]):
                raise _Found(f"an attribute xacro:{local}")
            if marks and any(mark in value for mark in XACRO_MARKS):
                raise _Found(f"an attribute {local!r} holding {describe(value)[1:-1]!r}")

    def text(value):
        if any(mark in value for mark in XACRO_MARKS):
            raise _Found(f"a text holding {describe(value.strip())[1:-1]!r}")

    parser.StartElementHandler = start
    if marks:
        parser.CharacterDataHandler = text
    try:
        parser.Parse(data, True)
    except _Found as found:
        return f"line {parser.CurrentLineNumber + cut}: {found}"
    except expat.ExpatError:
        return None
    return None


#: Encodings in which the bytes of ``${``, ``$(`` and ``xacro`` are those characters' ASCII.
ASCII_ENCODINGS = ("utf-8", "utf8", "us-ascii", "ascii", "iso-8859-1", "latin-1", "latin1")


def _may_hold(data: bytes) -> tuple[bool, bool]:
    """Whether the parsed document can hold xacro's markers (``${``, ``$(``) and a xacro
    namespace, read off the bytes: in an ASCII-compatible encoding without character
    references (``&#36;`` is a ``$``) a marker or a name in the document is one in the bytes
    (entities are refused before, ``&amp;`` and the like make no ``$``, ``{``, ``(`` or letter).
    Otherwise both are True and the whole document is read. Skipping what cannot be there
    spares the parser a Python call per text (most of a URDF's are blank).

    >>> _may_hold(b'<robot name="r"><link name="a"/></robot>')
    (False, False)
    >>> _may_hold(b'<robot><link name="&#36;{a}"/></robot>')      # a character reference
    (True, True)
    """
    import re

    declared = re.match(rb'(?:\xef\xbb\xbf)?<\?xml[^>]*?encoding\s*=\s*["\']([^"\']*)', data)
    encoding = declared.group(1).decode("ascii", "replace").lower() if declared else "utf-8"
    if b"&#" in data or b"\0" in data or encoding not in ASCII_ENCODINGS:
        return True, True
    return b"${" in data or b"$(" in data, b"xacro" in data.lower()


def tidy_ends(data: bytes) -> tuple[bytes, int]:
    r"""The bytes with what every URDF reader forgives and XML does not cut away: blank lines
    before the ``<?xml ...?>`` declaration, NUL bytes after the end (a C program's string
    terminator); and the number of lines cut from the start (to keep line numbers right).

    >>> tidy_ends(b'\n\n<?xml version="1.0"?><robot/>\0')
    (b'<?xml version="1.0"?><robot/>', 2)
    """
    data = data.rstrip(b"\0")
    head = data.lstrip(b" \t\r\n")
    if head.startswith(b"<?xml") and len(head) < len(data):
        return head, data[: len(data) - len(head)].count(b"\n")
    return data, 0


def parse_xml(data: bytes, path):
    """The root element of ``data``, or a one-line RobotFileError (not XML, a DTD or an
    entity, xacro elements without their namespace).

    >>> parse_xml(b'<robot name="arm"><link name="base"/></robot>', "arm.urdf").get("name")
    'arm'
    >>> parse_xml(b"hello", "x.urdf")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    course_kin.model.file_limits.RobotFileError: x.urdf: not XML (a URDF starts with '<'), ...
    """
    from xml.etree.ElementTree import ParseError

    import defusedxml
    from defusedxml import ElementTree as SafeET

    head = data.lstrip(b"\xef\xbb\xbf \t\r\n")[:1]
    if head != b"<":
        _fail(path, "not XML (a URDF starts with '<'), got text that does not")
    try:
        return SafeET.fromstring(data, forbid_dtd=True, forbid_entities=True,
                                 forbid_external=True)
    except defusedxml.DefusedXmlException as exc:
        _fail(path, f"refused: a DTD or entity declaration in untrusted XML "
                    f"({type(exc).__name__}); a URDF needs none")
    except ParseError as exc:
        if "unbound prefix" in str(exc) and b"xacro:" in data:
            _fail(path, f"xacro content, not a plain URDF ({exc}: a xacro: element without "
                        "its namespace): expand it first (xacro FILE.urdf.xacro > FILE.urdf)")
        _fail(path, f"not well-formed XML ({exc})")
    except (ValueError, UnicodeError) as exc:
        _fail(path, f"not readable XML ({type(exc).__name__})")
