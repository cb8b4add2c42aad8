"""Hostile inputs for the FBX, USD, COLLADA, 3MF, 3DS and AMF readers: each file breaks one rule
(truncation, wrong magic, huge counts, zip bombs, entity expansion, scene-graph cycles, NaN) and
must be refused with a clean error naming the file, within 1 s, with nothing written.
Written by make-format-fixtures.py (or alone: `python3 scripts/hostile_formats.py DIR`); the
standard library only, so any Python 3 runs it. Each file is listed in DIR/hostile.json.
"""

import json
import os
import struct
import sys
import zipfile
import zlib

# A tetrahedron: the smallest closed mesh, the base every hostile file corrupts.
TET_V = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)]
TET_F = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
FIXED_TIME = (2026, 1, 1, 0, 0, 0)


# ---- FBX binary (7.4: 32-bit record offsets) -------------------------------------------------

def fbx_prop(value):
    """One FBX property record: ints as 'L', floats as 'D', str as 'S', tuples (code, list) as arrays."""
    if isinstance(value, tuple):
        code, items = value
        fmt = {'d': 'd', 'i': 'i', 'l': 'q', 'f': 'f'}[code]
        raw = struct.pack(f'<{len(items)}{fmt}', *items)
        return code.encode() + struct.pack('<III', len(items), 0, len(raw)) + raw
    if isinstance(value, bool):
        return b'C' + (b'\x01' if value else b'\x00')
    if isinstance(value, int):
        return b'L' + struct.pack('<q', value)
    if isinstance(value, float):
        return b'D' + struct.pack('<d', value)
    raw = value.encode() if isinstance(value, str) else value
    return b'S' + struct.pack('<I', len(raw)) + raw


def fbx_node(name, props, children, offset):
    """A node record starting at file offset `offset` (end offsets are absolute)."""
    prop_bytes = b''.join(fbx_prop(p) for p in props)
    head_len = 13 + len(name) + len(prop_bytes)
    body = b''
    for child in children:
        body += fbx_node(*child, offset + head_len + len(body))
    if children:
        body += b'\x00' * 13  # the null record that closes a child list
    end = offset + head_len + len(body)
    return struct.pack('<III', end, len(props), len(prop_bytes)) + bytes([len(name)]) + name.encode() + prop_bytes + body


FBX_MAGIC = b'Kaydara FBX Binary  \x00\x1a\x00'


def fbx_binary(vertices=None, indices=None, connections=None):
    flat = [c for v in (vertices or TET_V) for c in v]
    # Polygon vertex indices: the last index of each polygon is stored as -(i + 1).
    pvi = []
    for f in indices or TET_F:
        pvi += [f[0], f[1], -(f[2] + 1)]
    conns = connections or [('OO', 20, 10), ('OO', 10, 0)]
    nodes = [
        ('FBXHeaderExtension', [], [('FBXHeaderVersion', [1003], []), ('FBXVersion', [7400], [])]),
        ('Objects', [], [
            ('Geometry', [20, 'tet\x00\x01Geometry', 'Mesh'], [
                ('Vertices', [('d', flat)], []), ('PolygonVertexIndex', [('i', pvi)], [])]),
            ('Model', [10, 'tet\x00\x01Model', 'Mesh'], [('Version', [232], [])]),
        ]),
        ('Connections', [], [('C', list(c), []) for c in conns]),
    ]
    out = FBX_MAGIC + struct.pack('<I', 7400)
    for n in nodes:
        out += fbx_node(*n, len(out))
    return out + b'\x00' * 13


def fbx_huge_array(compressed):
    """A Vertices array that claims 2^31 - 1 doubles in a few bytes (raw or zlib-encoded)."""
    good = fbx_binary()
    at = good.index(b'Vertices') + len(b'Vertices')
    code, count, enc, size = struct.unpack_from('<cIII', good, at)
    patched = bytearray(good)
    if compressed:
        payload = zlib.compress(struct.pack('<12d', *[c for v in TET_V for c in v]))
        # The same record length: replace the raw doubles by the zlib bytes plus padding.
        body = payload + b'\x00' * (size - len(payload))
        struct.pack_into('<III', patched, at + 1, 0x7FFFFFFF, 1, len(payload))
        patched[at + 13:at + 13 + size] = body
    else:
        struct.pack_into('<I', patched, at + 1, 0x7FFFFFFF)
    return bytes(patched)


def fbx_end_offset_loop():
    """The first node's end offset points at the file's start: a reader that follows it loops."""
    good = bytearray(fbx_binary())
    struct.pack_into('<I', good, 27, 0)
    return bytes(good)


# ---- FBX ASCII -------------------------------------------------------------------------------

def fbx_ascii(vertices=None, count=None, body_extra=''):
    flat = ','.join(repr(c) if c == c else 'nan' for v in (vertices or TET_V) for c in v)
    pvi = ','.join(str(i) for f in TET_F for i in (f[0], f[1], -(f[2] + 1)))
    n = count if count is not None else len(flat.split(','))
    return (
        '; FBX 7.4.0 project file\n'
        'FBXHeaderExtension:  {\n\tFBXHeaderVersion: 1003\n\tFBXVersion: 7400\n}\n'
        'Objects:  {\n'
        '\tGeometry: 20, "Geometry::tet", "Mesh" {\n'
        f'\t\tVertices: *{n} {{\n\t\t\ta: {flat}\n\t\t}}\n'
        f'\t\tPolygonVertexIndex: *12 {{\n\t\t\ta: {pvi}\n\t\t}}\n'
        '\t}\n'
        '\tModel: 10, "Model::tet", "Mesh" {\n\t\tVersion: 232\n\t}\n'
        f'{body_extra}'
        '}\n'
        'Connections:  {\n\tC: "OO",20,10\n\tC: "OO",10,0\n}\n'
    ).encode()


# ---- USD: USDA text, USDC crate header, USDZ zip ---------------------------------------------

def usda(points=None, extra=''):
    pts = ', '.join('(' + ', '.join(repr(c) if c == c else 'nan' for c in v) + ')' for v in (points or TET_V))
    idx = ', '.join(str(i) for f in TET_F for i in f)
    return (
        '#usda 1.0\n(\n    defaultPrim = "root"\n    metersPerUnit = 1\n    upAxis = "Y"\n)\n\n'
        'def Xform "root"\n{\n'
        '    def Mesh "tet"\n    {\n'
        f'        int[] faceVertexCounts = [3, 3, 3, 3]\n'
        f'        int[] faceVertexIndices = [{idx}]\n'
        f'        point3f[] points = [{pts}]\n'
        '    }\n'
        f'{extra}'
        '}\n'
    ).encode()


def usda_reference_cycle():
    """Two prims that reference each other: composition that never ends if followed blindly."""
    return (
        '#usda 1.0\n(\n    defaultPrim = "a"\n)\n\n'
        'def Xform "a" (\n    references = </b>\n)\n{\n}\n\n'
        'def Xform "b" (\n    references = </a>\n)\n{\n}\n'
    ).encode()


def usdc_header(toc_offset, sections=None):
    """A USDC crate: 'PXR-USDC', version 0.8.0, the table-of-contents offset, then a TOC."""
    head = b'PXR-USDC' + bytes([0, 8, 0, 0, 0, 0, 0, 0]) + struct.pack('<Q', toc_offset)
    head += b'\x00' * (88 - len(head))
    if sections is None:
        return head
    toc = struct.pack('<Q', len(sections))
    for name, start, size in sections:
        toc += name.encode().ljust(16, b'\x00') + struct.pack('<QQ', start, size)
    return head + toc


def usdz(entries, stored=True):
    """A USDZ is an uncompressed zip whose first entry is the layer; entries: (name, bytes)."""
    from io import BytesIO
    buf = BytesIO()
    with zipfile.ZipFile(buf, 'w', zipfile.ZIP_STORED if stored else zipfile.ZIP_DEFLATED) as z:
        for name, data in entries:
            info = zipfile.ZipInfo(name, date_time=FIXED_TIME)
            info.compress_type = zipfile.ZIP_STORED if stored else zipfile.ZIP_DEFLATED
            z.writestr(info, data)
    return buf.getvalue()


# ---- Zip bombs -------------------------------------------------------------------------------

def deflate_zeros(size):
    c = zlib.compressobj(9, zlib.DEFLATED, -15)
    chunk = b'\x00' * (1 << 20)
    out = b''
    left = size
    while left > 0:
        n = min(left, len(chunk))
        out += c.compress(chunk[:n])
        left -= n
    return out + c.flush()


def zip_overlapping_bomb(entry_names, size):
    """One deflated blob of `size` zero bytes, and a central directory whose every entry points
    at it: the archive is small, the sum of its entries is len(entry_names) * size."""
    data = deflate_zeros(size)
    crc = zlib.crc32(b'\x00' * size) if size <= (1 << 26) else 0
    name0 = entry_names[0].encode()
    local = struct.pack('<IHHHHHIIIHH', 0x04034B50, 20, 0, 8, 0, 0x5A21, crc, len(data), size, len(name0), 0) + name0
    central = b''
    for name in entry_names:
        n = name.encode()
        central += struct.pack('<IHHHHHHIIIHHHHHII', 0x02014B50, 20, 20, 0, 8, 0, 0x5A21, crc, len(data), size,
                               len(n), 0, 0, 0, 0, 0, 0) + n
    body = local + data
    eocd = struct.pack('<IHHHHIIH', 0x06054B50, 0, 0, len(entry_names), len(entry_names), len(central), len(body), 0)
    return body + central + eocd


def zip_size_lie(name, real_size, claimed_size):
    """An entry whose headers claim `claimed_size` bytes but whose data inflates to `real_size`."""
    data = deflate_zeros(real_size)
    n = name.encode()
    local = struct.pack('<IHHHHHIIIHH', 0x04034B50, 20, 0, 8, 0, 0x5A21, 0, len(data), claimed_size, len(n), 0) + n
    central = struct.pack('<IHHHHHHIIIHHHHHII', 0x02014B50, 20, 20, 0, 8, 0, 0x5A21, 0, len(data), claimed_size,
                          len(n), 0, 0, 0, 0, 0, 0) + n
    body = local + data
    return body + central + struct.pack('<IHHHHIIH', 0x06054B50, 0, 0, 1, 1, len(central), len(body), 0)


# ---- XML: entity expansion, external entities ------------------------------------------------

def billion_laughs(root_open, root_close):
    ents = ['<!ENTITY lol0 "lollollollollollollollollollol">']
    for i in range(1, 10):
        ents.append(f'<!ENTITY lol{i} "' + f'&lol{i - 1};' * 10 + '">')
    return ('<?xml version="1.0" encoding="UTF-8"?>\n<!DOCTYPE root [\n' + '\n'.join(ents) + '\n]>\n'
            + root_open + '&lol9;' + root_close).encode()


def external_entity(root_open, root_close):
    return ('<?xml version="1.0" encoding="UTF-8"?>\n<!DOCTYPE root [\n'
            '<!ENTITY xxe SYSTEM "file:///etc/passwd">\n]>\n' + root_open + '&xxe;' + root_close).encode()


def deep_nesting(open_tag, close_tag, depth=2000):
    return ('<?xml version="1.0"?>\n' + open_tag * depth + close_tag * depth).encode()


# ---- 3MF -------------------------------------------------------------------------------------

CT = ('<?xml version="1.0" encoding="UTF-8"?>\n<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">'
      '<Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/>'
      '<Default Extension="model" ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/></Types>')
RELS = ('<?xml version="1.0" encoding="UTF-8"?>\n<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">'
        '<Relationship Target="/3D/3dmodel.model" Id="rel0" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/>'
        '</Relationships>')
NS = 'http://schemas.microsoft.com/3dmanufacturing/core/2015/02'


def model_xml(vertices=None, triangles=None, objects=None, build=None, vertex_text=None):
    def mesh_obj(oid):
        vs = vertex_text or ''.join(
            f'<vertex x="{x}" y="{y}" z="{z}"/>' for x, y, z in (vertices or TET_V))
        ts = ''.join(f'<triangle v1="{a}" v2="{b}" v3="{c}"/>' for a, b, c in (triangles or TET_F))
        return f'<object id="{oid}" type="model"><mesh><vertices>{vs}</vertices><triangles>{ts}</triangles></mesh></object>'
    objs = objects if objects is not None else mesh_obj(1)
    items = build if build is not None else '<item objectid="1"/>'
    return (f'<?xml version="1.0" encoding="UTF-8"?>\n<model unit="millimeter" xml:lang="en-US" xmlns="{NS}">'
            f'<resources>{objs}</resources><build>{items}</build></model>')


def three_mf(model, extra=(), rels=RELS, ct=CT, model_name='3D/3dmodel.model'):
    from io import BytesIO
    buf = BytesIO()
    with zipfile.ZipFile(buf, 'w', zipfile.ZIP_DEFLATED) as z:
        for name, data in [('[Content_Types].xml', ct), ('_rels/.rels', rels), (model_name, model), *extra]:
            info = zipfile.ZipInfo(name, date_time=FIXED_TIME)
            info.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(info, data)
    return buf.getvalue()


def three_mf_component_cycle():
    tet = ''.join(f'<vertex x="{x}" y="{y}" z="{z}"/>' for x, y, z in TET_V)
    tri = ''.join(f'<triangle v1="{a}" v2="{b}" v3="{c}"/>' for a, b, c in TET_F)
    objs = (f'<object id="1"><mesh><vertices>{tet}</vertices><triangles>{tri}</triangles></mesh></object>'
            '<object id="2"><components><component objectid="3"/><component objectid="1"/></components></object>'
            '<object id="3"><components><component objectid="2"/></components></object>')
    return three_mf(model_xml(objects=objs, build='<item objectid="2"/>'))


# ---- COLLADA ---------------------------------------------------------------------------------

def dae(positions=None, count=None, nodes=None, library_nodes=''):
    flat = ' '.join(repr(c) if c == c else 'NaN' for v in (positions or TET_V) for c in v)
    n = count if count is not None else len(flat.split())
    idx = ' '.join(str(i) for f in TET_F for i in f)
    scene_nodes = nodes or ('<node id="n"><instance_geometry url="#tet"/></node>')
    return (
        '<?xml version="1.0" encoding="utf-8"?>\n'
        '<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">'
        '<asset><unit meter="1" name="meter"/><up_axis>Y_UP</up_axis></asset>'
        '<library_geometries><geometry id="tet"><mesh>'
        f'<source id="p"><float_array id="pa" count="{n}">{flat}</float_array>'
        f'<technique_common><accessor source="#pa" count="{n // 3}" stride="3">'
        '<param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>'
        '</accessor></technique_common></source>'
        '<vertices id="v"><input semantic="POSITION" source="#p"/></vertices>'
        f'<triangles count="4"><input semantic="VERTEX" source="#v" offset="0"/><p>{idx}</p></triangles>'
        f'</mesh></geometry></library_geometries>{library_nodes}'
        f'<library_visual_scenes><visual_scene id="s">{scene_nodes}</visual_scene></library_visual_scenes>'
        '<scene><instance_visual_scene url="#s"/></scene></COLLADA>'
    ).encode()


def dae_node_cycle():
    lib = ('<library_nodes><node id="a"><instance_node url="#b"/><instance_geometry url="#tet"/></node>'
           '<node id="b"><instance_node url="#a"/></node></library_nodes>')
    return dae(nodes='<node id="root"><instance_node url="#a"/></node>', library_nodes=lib)


# ---- 3DS -------------------------------------------------------------------------------------

def chunk(cid, body):
    return struct.pack('<HI', cid, 6 + len(body)) + body


def tds(vertices=None, count=None, faces=None):
    vs = vertices or TET_V
    n = count if count is not None else len(vs)
    verts = struct.pack('<H', n) + b''.join(struct.pack('<3f', *v) for v in vs)
    fs = faces or TET_F
    face_body = struct.pack('<H', len(fs)) + b''.join(struct.pack('<4H', a, b, c, 0) for a, b, c in fs)
    trimesh = chunk(0x4100, chunk(0x4110, verts) + chunk(0x4120, face_body))
    obj = chunk(0x4000, b'tet\x00' + trimesh)
    editor = chunk(0x3D3D, chunk(0x3D3E, struct.pack('<I', 3)) + obj)
    return chunk(0x4D4D, chunk(0x0002, struct.pack('<I', 3)) + editor)


def tds_zero_length_chunk():
    """A chunk whose length is 0: a reader that advances by the length never moves on."""
    good = bytearray(tds())
    at = good.index(struct.pack('<H', 0x4000))
    struct.pack_into('<I', good, at + 2, 0)
    return bytes(good)


# ---- AMF -------------------------------------------------------------------------------------

def amf(vertices=None, triangles=None):
    vs = ''.join('<vertex><coordinates>' + ''.join(f'<{a}>{c if c == c else "NaN"}</{a}>' for a, c in zip('xyz', v))
                 + '</coordinates></vertex>' for v in (vertices or TET_V))
    ts = ''.join(f'<triangle><v1>{a}</v1><v2>{b}</v2><v3>{c}</v3></triangle>' for a, b, c in (triangles or TET_F))
    return (f'<?xml version="1.0" encoding="UTF-8"?>\n<amf unit="millimeter" version="1.1"><object id="0"><mesh>'
            f'<vertices>{vs}</vertices><volume>{ts}</volume></mesh></object></amf>').encode()


def zipped(name, data):
    from io import BytesIO
    buf = BytesIO()
    with zipfile.ZipFile(buf, 'w', zipfile.ZIP_DEFLATED) as z:
        info = zipfile.ZipInfo(name, date_time=FIXED_TIME)
        info.compress_type = zipfile.ZIP_DEFLATED
        z.writestr(info, data)
    return buf.getvalue()


NAN_V = [(0.0, 0.0, 0.0), (float('nan'), 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)]

BOMB = 64 << 20  # each bomb entry inflates to 64 MiB of zeros (a 64 KiB file)
MANY = [f'3D/part{i}.model' for i in range(64)]  # 64 entries x 64 MiB = 4 GiB claimed


def hostile_files():
    """(file name, what it breaks, bytes) for every hostile input."""
    good_fbx = fbx_binary()
    good_3mf = three_mf(model_xml())
    good_usdz = usdz([('tet.usda', usda())])
    laughs_3mf = billion_laughs(f'<model xmlns="{NS}"><resources><object id="1"><metadata name="x">', '</metadata></object></resources><build/></model>')
    return [
        # FBX binary
        ('truncated.fbx', 'FBX binary cut in the middle of a node record', good_fbx[:len(good_fbx) // 2]),
        ('header-only.fbx', 'FBX binary with the magic and version only', good_fbx[:27]),
        ('wrong-magic.fbx', 'FBX binary whose magic is misspelt', b'Kaydara FBX Binery  ' + good_fbx[20:]),
        ('huge-array.fbx', 'Vertices array claiming 2^31-1 doubles', fbx_huge_array(False)),
        ('huge-compressed-array.fbx', 'zlib Vertices array claiming 2^31-1 doubles', fbx_huge_array(True)),
        ('end-offset-loop.fbx', 'a node whose end offset points back to the start', fbx_end_offset_loop()),
        ('nan.fbx', 'a NaN vertex coordinate', fbx_binary(vertices=NAN_V)),
        ('model-cycle.fbx', 'Model parented to itself through another model (connection cycle)',
         fbx_binary(connections=[('OO', 20, 10), ('OO', 10, 11), ('OO', 11, 10)])),
        # FBX ASCII
        ('truncated-ascii.fbx', 'ASCII FBX with unbalanced braces', fbx_ascii()[:300]),
        ('nan-ascii.fbx', 'ASCII FBX with a nan coordinate', fbx_ascii(vertices=NAN_V)),
        ('huge-count-ascii.fbx', 'ASCII FBX array declaring *2147483647 values', fbx_ascii(count=2147483647)),
        ('deep-ascii.fbx', 'ASCII FBX nested 2,000 levels deep', fbx_ascii(body_extra='\tX: {' * 2000 + '}' * 2000 + '\n')),
        ('not-fbx.fbx', 'a .fbx that is neither binary nor ASCII FBX', b'\x7fELF\x02\x01\x01' + b'\x00' * 64),
        # USD
        ('truncated.usdz', 'USDZ cut in the middle of its only entry', good_usdz[:len(good_usdz) // 2]),
        ('wrong-magic.usdz', 'USDZ that is not a zip', b'PK\x05\x05' + good_usdz[4:]),
        ('bomb.usdz', 'USDZ whose 64 entries share one blob: 4 GiB claimed', zip_overlapping_bomb(
            ['tet.usdc'] + [f'x{i}.usdc' for i in range(63)], BOMB)),
        ('size-lie.usdz', 'USDZ entry claiming 100 bytes that inflates to 64 MiB', zip_size_lie('tet.usda', BOMB, 100)),
        ('nan.usda', 'USDA with a nan point', usda(points=NAN_V)),
        ('reference-cycle.usda', 'two prims that reference each other', usda_reference_cycle()),
        ('deep.usda', 'USDA nested 2,000 prims deep', usda(extra='def Xform "x" {\n' * 2000 + '}\n' * 2000)),
        ('truncated.usda', 'USDA cut in the middle of a prim', usda()[:200]),
        ('toc-past-end.usdc', 'USDC whose table of contents lies past the end', usdc_header(1 << 40)),
        ('huge-sections.usdc', 'USDC table of contents with 2^40 sections', usdc_header(88)[:88] + struct.pack('<Q', 1 << 40)),
        ('section-past-end.usdc', 'USDC section extending past the end of the file',
         usdc_header(88, [('TOKENS', 200, 1 << 32), ('FIELDS', 300, 1 << 33)])),
        ('wrong-magic.usdc', 'USDC whose magic is misspelt', b'PXR-USDX' + usdc_header(88)[8:]),
        # COLLADA
        ('billion-laughs.dae', 'entity expansion to 10^9 characters', billion_laughs('<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1"><asset><title>', '</title></asset></COLLADA>')),
        ('external-entity.dae', 'an external entity naming /etc/passwd', external_entity('<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1"><asset><title>', '</title></asset></COLLADA>')),
        ('truncated.dae', 'COLLADA cut in the middle of an element', dae()[:500]),
        ('nan.dae', 'a NaN position', dae(positions=NAN_V)),
        ('huge-count.dae', 'float_array and accessor declaring 2^31-1 values', dae(count=2147483647)),
        ('node-cycle.dae', 'two library nodes that instance each other', dae_node_cycle()),
        ('deep.dae', 'XML nested 2,000 elements deep', deep_nesting('<node>', '</node>')),
        ('not-xml.dae', 'a .dae that is not XML', b'\x00\x01\x02 definitely not collada'),
        # 3MF
        ('truncated.3mf', '3MF zip cut in half', good_3mf[:len(good_3mf) // 2]),
        ('wrong-magic.3mf', '3MF that is not a zip', b'PK\x07\x08' + good_3mf[4:]),
        ('bomb.3mf', '3MF whose 64 model parts share one blob: 4 GiB claimed', zip_overlapping_bomb(['3D/3dmodel.model'] + MANY[1:], BOMB)),
        ('size-lie.3mf', '3MF model part claiming 100 bytes that inflates to 64 MiB', zip_size_lie('3D/3dmodel.model', BOMB, 100)),
        ('billion-laughs.3mf', 'model part with entity expansion to 10^9 characters', three_mf(laughs_3mf)),
        ('external-entity.3mf', 'model part with an external entity', three_mf(external_entity(f'<model xmlns="{NS}"><resources><object id="1"><metadata name="x">', '</metadata></object></resources><build/></model>'))),
        ('component-cycle.3mf', 'objects whose components contain each other', three_mf_component_cycle()),
        ('nan.3mf', 'a vertex coordinate NaN (not an ST_Number)', three_mf(model_xml(vertex_text='<vertex x="NaN" y="0" z="0"/><vertex x="1" y="0" z="0"/><vertex x="0" y="1" z="0"/><vertex x="0" y="0" z="1"/>'))),
        ('overflow.3mf', 'a vertex coordinate 1e999 (infinite as a double)', three_mf(model_xml(vertex_text='<vertex x="1e999" y="0" z="0"/><vertex x="1" y="0" z="0"/><vertex x="0" y="1" z="0"/><vertex x="0" y="0" z="1"/>'))),
        ('index-out-of-range.3mf', 'a triangle naming vertex 99 of 4', three_mf(model_xml(triangles=[(0, 1, 99), *TET_F[1:]]))),
        ('no-model.3mf', 'rels name a model part the zip lacks', three_mf(model_xml(), model_name='3D/other.model')),
        ('no-rels.3mf', 'a zip without _rels/.rels', zipped('3D/3dmodel.model', model_xml())),
        ('missing-object.3mf', 'a build item naming an object that does not exist', three_mf(model_xml(build='<item objectid="7"/>'))),
        ('deep.3mf', 'model part nested 2,000 elements deep', three_mf(deep_nesting('<x>', '</x>'))),
        ('bad-transform.3mf', 'a build transform with 5 numbers', three_mf(model_xml(build='<item objectid="1" transform="1 0 0 0 1"/>'))),
        # 3DS
        ('truncated.3ds', '3DS cut inside the vertex list', tds()[:60]),
        ('wrong-magic.3ds', '3DS whose main chunk is not 0x4D4D', b'\x4e\x4e' + tds()[2:]),
        ('huge-count.3ds', 'vertex chunk declaring 65,535 vertices for 4', tds(count=65535)),
        ('zero-length-chunk.3ds', 'a chunk of length 0 (a reader that trusts it never advances)', tds_zero_length_chunk()),
        ('chunk-past-end.3ds', 'the main chunk claiming 4 GiB', struct.pack('<HI', 0x4D4D, 0xFFFFFFFF) + tds()[6:]),
        ('nan.3ds', 'a NaN vertex coordinate', tds(vertices=NAN_V)),
        ('index-out-of-range.3ds', 'a face naming vertex 99 of 4', tds(faces=[(0, 1, 99), *TET_F[1:]])),
        # AMF
        ('billion-laughs.amf', 'entity expansion to 10^9 characters', billion_laughs('<amf><metadata type="name">', '</metadata></amf>')),
        ('external-entity.amf', 'an external entity naming /etc/passwd', external_entity('<amf><metadata type="name">', '</metadata></amf>')),
        ('truncated.amf', 'AMF cut in the middle of an element', amf()[:250]),
        ('nan.amf', 'a NaN coordinate', amf(vertices=NAN_V)),
        ('index-out-of-range.amf', 'a triangle naming vertex 99 of 4', amf(triangles=[(0, 1, 99), *TET_F[1:]])),
        ('bomb.amf', 'zipped AMF whose entry inflates to 64 MiB', zip_size_lie('x.amf', BOMB, 100)),
        ('wrong-root.amf', 'XML whose root is not <amf>', b'<?xml version="1.0"?><notamf><object/></notamf>'),
        ('deep.amf', 'AMF nested 2,000 elements deep', deep_nesting('<object>', '</object>')),
    ]


def write_all(folder):
    os.makedirs(folder, exist_ok=True)
    listing = []
    for name, what, data in hostile_files():
        with open(os.path.join(folder, name), 'wb') as f:
            f.write(data)
        listing.append({'file': name, 'breaks': what, 'bytes': len(data)})
    with open(os.path.join(folder, 'hostile.json'), 'w') as f:
        json.dump(listing, f, indent=1)
        f.write('\n')
    return listing


if __name__ == '__main__':
    files = write_all(sys.argv[1] if len(sys.argv) > 1 else 'hostile')
    print(f'{len(files)} hostile files, {sum(f["bytes"] for f in files) / 1e3:.0f} kB')
