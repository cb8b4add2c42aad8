"""Makes tests/fixtures/formats-ext/: the shared test models, unmarked and marked with meshmark's
CLI, exported by real editors and libraries to FBX, USD, COLLADA, 3MF, 3DS and AMF, plus the
hostile files every new reader must refuse. Re-runnable; see tests/fixtures/formats-ext/README.md.

Run from the repository root, after `npm run build`, with Debian's assimp-utils installed:

    python3.11 -m venv /work/venv-bpy
    /work/venv-bpy/bin/pip install bpy==5.0.1 lib3mf==2.5.0 trimesh==5.2.0 pycollada==0.9.3 lxml scipy pillow
    /work/venv-bpy/bin/python scripts/make-format-fixtures.py [--only NAME ...] [--hostile-only]

Why each generator: Blender (bpy) is the editor people export FBX and USD with; Blender 5 has no
COLLADA exporter, so COLLADA, ASCII FBX and 3DS come from assimp (the converter most pipelines
use) and from trimesh/pycollada; 3MF from lib3mf (the 3MF Consortium's reference library) and
trimesh; AMF from the small writer below (no maintained AMF exporter is packaged here).
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import zipfile

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), '..'))
MESHES = os.path.join(ROOT, 'tests', 'fixtures', 'meshes')
OUT = os.path.join(ROOT, 'tests', 'fixtures', 'formats-ext')
CLI = os.environ.get('MESHMARK_CLI', os.path.join(ROOT, 'dist', 'cli', 'main.js'))

# The passphrase and messages the marked fixtures carry; the tests read them from manifest.json.
KEY = 'formats fixture key'

# Sources: a glTF with one mesh under a scaled node, an OBJ, and a glTF with several meshes in a
# node hierarchy (world transforms must be applied and every mesh read).
SOURCES = {
    'duck': {'file': 'Duck.glb', 'message': 'duck23'},
    'spot': {'file': 'spot.obj', 'message': 'spot23'},
    'truck': {'file': 'CesiumMilkTruck.glb', 'message': 'truck23'},
    'box': {'file': 'BoxTextured.glb', 'message': 'box23'},
}

# What each variant is exported to, as `<generator>.<kind>`; kept to a few hundred kB per format.
# The marked Duck goes everywhere (the numbers); the truck covers hierarchies and several
# meshes; the unmarked Duck is the negative control; the spot (an OBJ original) is the STL -> 3MF
# -> STL round trip and one file per remaining format.
JOBS = {
    'duck.marked': ['blender.fbx', 'blender.usdz', 'blender.usda', 'assimp.ascii.fbx', 'assimp.dae',
                    'assimp.3ds', 'lib3mf.3mf', 'trimesh.3mf', 'meshmark.amf.zip'],
    'duck': ['blender.fbx', 'lib3mf.3mf'],
    'truck.marked': ['blender.fbx', 'blender.usdc', 'assimp.ascii.fbx', 'trimesh.dae', 'assimp.3ds',
                     'lib3mf-components.3mf', 'meshmark.amf.zip'],
    'spot.marked': ['assimp.3ds'],
    'box': ['meshmark.amf'],
}

def run(cmd, **kw):
    """Runs a command, failing loudly with its output when it fails."""
    res = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if res.returncode != 0:
        sys.exit(f'failed ({res.returncode}): {" ".join(cmd)}\n{res.stdout[-2000:]}\n{res.stderr[-2000:]}')
    return res.stdout


def mark(name, src, work):
    """Marks one source with the CLI; returns the marked file's path."""
    ext = os.path.splitext(src['file'])[1]
    out = os.path.join(work, f"{name}.marked{ext}")
    run(['node', CLI, 'embed', os.path.join(MESHES, src['file']), out, '--key', KEY,
         '--message', src['message'], '--json'])
    return out


# ---- Blender: FBX (binary, default settings), USDZ, USDC, USDA ------------------------------

def blender_import(path):
    import bpy
    bpy.ops.wm.read_factory_settings(use_empty=True)
    if path.endswith('.obj'):
        bpy.ops.wm.obj_import(filepath=path)
    else:
        bpy.ops.import_scene.gltf(filepath=path)


def blender_exports(path, stem, entries, kinds):
    """FBX and USD from Blender. FBX and USDZ/USDC with the exporters' defaults (as a user would
    save); USDA without normals, UVs and materials, to keep a text fixture small."""
    import bpy
    blender_import(path)
    version = bpy.app.version_string
    jobs = [
        ('fbx', f'{stem}.blender.fbx', lambda f: bpy.ops.export_scene.fbx(filepath=f), 'FBX binary, default settings'),
        ('usdz', f'{stem}.blender.usdz', lambda f: bpy.ops.wm.usd_export(filepath=f), 'USDZ, default settings'),
        ('usdc', f'{stem}.blender.usdc', lambda f: bpy.ops.wm.usd_export(filepath=f), 'USDC, default settings'),
        ('usda', f'{stem}.blender.usda', lambda f: bpy.ops.wm.usd_export(
            filepath=f, export_normals=False, export_uvmaps=False, export_materials=False,
            export_mesh_colors=False), 'USDA without normals, UVs, materials'),
    ]
    for fmt, name, write, how in jobs:
        if fmt not in kinds:
            continue
        write(os.path.join(OUT, name))
        entries.append({'file': name, 'format': fmt, 'generator': f'Blender {version} (bpy)', 'how': how})
    # Blender's USD exporter writes textures beside a .usdc/.usda; the fixtures do not need them.
    shutil.rmtree(os.path.join(OUT, 'textures'), ignore_errors=True)


# ---- assimp: ASCII FBX, COLLADA, 3DS --------------------------------------------------------

def assimp_version():
    out = run(['assimp', 'version'])
    for line in out.splitlines():
        if 'Version' in line:
            return 'assimp ' + line.split('Version')[-1].split()[0]  # "Version 5.2 -debug ..." -> 5.2
    return 'assimp'


def geometry_only(path, work, stem):
    """The source as a binary PLY of world-space positions and faces (float32, as the glTF holds
    them): assimp then writes no normals, UVs or textures, which keeps its text output small."""
    import numpy as np
    import trimesh
    scene = trimesh.load(path, force='scene', process=False)
    parts = []
    for node in scene.graph.nodes_geometry:
        transform, geom_name = scene.graph[node]
        geom = scene.geometry[geom_name]
        v = trimesh.transformations.transform_points(np.asarray(geom.vertices, dtype=np.float64), transform)
        parts.append((v, np.asarray(geom.faces)))
    verts, faces, base = [], [], 0
    for v, f in parts:
        verts.append(v)
        faces.append(f + base)
        base += len(v)
    mesh = trimesh.Trimesh(np.vstack(verts).astype(np.float32), np.vstack(faces), process=False)
    out = os.path.join(work, f'{stem}.geometry.ply')
    mesh.export(out, file_type='ply', encoding='binary')
    return out


def assimp_exports(path, work, stem, entries, version, kinds):
    plain = geometry_only(path, work, stem)
    jobs = [
        ('ascii.fbx', 'fbxa', f'{stem}.assimp.ascii.fbx', plain, 'FBX ASCII 7.5 from the geometry alone'),
        ('dae', 'collada', f'{stem}.assimp.dae', path, 'COLLADA 1.4 from the source file'),
        ('3ds', '3ds', f'{stem}.assimp.3ds', plain, '3DS from the geometry alone'),
    ]
    for kind, fmt, name, src, how in jobs:
        if kind not in kinds:
            continue
        dest = os.path.join(OUT, name)
        # An absolute output path: assimp's COLLADA exporter names textures after it.
        run(['assimp', 'export', src, dest, f'-f{fmt}'], cwd=work)
        entries.append({'file': name, 'format': {'fbxa': 'fbx', 'collada': 'dae'}.get(fmt, fmt),
                        'generator': version, 'how': how})
    for f in os.listdir(OUT):
        if f.startswith(stem) and f.endswith('.png'):
            os.remove(os.path.join(OUT, f))


# ---- trimesh (pycollada): COLLADA, 3MF ------------------------------------------------------

def plain_scene(path):
    """The source as a trimesh scene of bare meshes (positions and faces), node transforms kept:
    what the geometry readers are checked on, without materials or textures to carry along."""
    import numpy as np
    import trimesh
    scene = trimesh.load(path, force='scene', process=False)
    plain = trimesh.Scene()
    for node in scene.graph.nodes_geometry:
        transform, geom_name = scene.graph[node]
        geom = scene.geometry[geom_name]
        mesh = trimesh.Trimesh(np.asarray(geom.vertices), np.asarray(geom.faces), process=False)
        plain.add_geometry(mesh, node_name=str(node), geom_name=str(node), transform=transform)
    return plain


def trimesh_dae(path, stem, entries):
    import trimesh
    scene = plain_scene(path)
    name = f'{stem}.trimesh.dae'
    # trimesh's COLLADA writer takes meshes in world space (one geometry each).
    with open(os.path.join(OUT, name), 'wb') as f:
        f.write(trimesh.exchange.dae.export_collada(list(scene.dump())))
    entries.append({'file': name, 'format': 'dae', 'generator': f'trimesh {trimesh.__version__} + pycollada',
                    'how': 'COLLADA 1.4, meshes in world space'})


def trimesh_3mf(path, stem, entries):
    import trimesh
    scene = plain_scene(path)
    name = f'{stem}.trimesh.3mf'
    with open(os.path.join(OUT, name), 'wb') as f:
        f.write(trimesh.exchange.threemf.export_3MF(scene))
    entries.append({'file': name, 'format': '3mf', 'generator': f'trimesh {trimesh.__version__}',
                    'how': '3MF, one object per mesh, node transforms on build items'})


# ---- lib3mf: 3MF with objects, components and build transforms ------------------------------

def lib3mf_write(path, dest, unit='millimeter', components=False):
    """Writes the source's meshes in their local coordinates, each node's world transform on its
    build item (or, with `components`, on a component of one assembly object)."""
    import numpy as np
    import trimesh
    import lib3mf
    wrapper = lib3mf.get_wrapper()
    model = wrapper.CreateModel()
    model.SetUnit(getattr(lib3mf.ModelUnit, {'millimeter': 'MilliMeter', 'inch': 'Inch'}[unit]))
    scene = trimesh.load(path, force='scene', process=False)
    assembly = model.AddComponentsObject() if components else None
    for node in scene.graph.nodes_geometry:
        transform, geom_name = scene.graph[node]
        geom = scene.geometry[geom_name]
        obj = model.AddMeshObject()
        obj.SetName(str(node))
        verts = [lib3mf.Position((lib3mf.ctypes.c_float * 3)(*map(float, v))) for v in np.asarray(geom.vertices)]
        tris = [lib3mf.Triangle((lib3mf.ctypes.c_uint32 * 3)(*map(int, t))) for t in np.asarray(geom.faces)]
        obj.SetGeometry(verts, tris)
        t = lib3mf.Transform()
        for col in range(4):
            for row in range(3):
                t.Fields[col][row] = float(transform[row][col])
        if assembly is not None:
            assembly.AddComponent(obj, t)
        else:
            model.AddBuildItem(obj, t)
    if assembly is not None:
        model.AddBuildItem(assembly, wrapper.GetIdentityTransform())
    model.QueryWriter('3mf').WriteToFile(dest)
    major, minor, micro = wrapper.GetLibraryVersion()
    return f'lib3mf {major}.{minor}.{micro}'


def lib3mf_exports(path, stem, entries, components):
    name = f'{stem}.lib3mf.3mf'
    version = lib3mf_write(path, os.path.join(OUT, name), components=components)
    entries.append({'file': name, 'format': '3mf', 'generator': version,
                    'how': 'components of one assembly object' if components else 'one object per mesh, transforms on build items'})


def stl_roundtrip(entries, source_stl_of):
    """STL -> 3MF -> STL through lib3mf: the 3MF the tests mark, and lib3mf's STL of a marked one."""
    import lib3mf
    wrapper = lib3mf.get_wrapper()
    major, minor, micro = wrapper.GetLibraryVersion()
    version = f'lib3mf {major}.{minor}.{micro}'
    for label, stl in source_stl_of.items():
        model = wrapper.CreateModel()
        model.QueryReader('stl').ReadFromFile(stl)
        name = f'{label}.lib3mf-from-stl.3mf'
        model.QueryWriter('3mf').WriteToFile(os.path.join(OUT, name))
        entries.append({'file': name, 'format': '3mf', 'generator': version, 'how': 'lib3mf STL reader then 3MF writer'})
        if not label.endswith('.marked'):
            continue  # the unmarked 3MF is what the tests mark; its way back is theirs
        back = wrapper.CreateModel()
        back.QueryReader('3mf').ReadFromFile(os.path.join(OUT, name))
        name = f'{label}.lib3mf-roundtrip.stl'
        back.QueryWriter('stl').WriteToFile(os.path.join(OUT, name))
        entries.append({'file': name, 'format': 'stl', 'generator': version, 'how': 'the 3MF above read and written as STL by lib3mf'})


def to_stl(path, work, stem):
    """The source as one binary STL in world space (trimesh), for the STL -> 3MF -> STL trip."""
    import trimesh
    mesh = trimesh.load(path, force='mesh', process=False)
    out = os.path.join(work, f'{stem}.stl')
    mesh.export(out, file_type='stl')
    return out


# ---- AMF: a small writer of our own ---------------------------------------------------------

def amf_text(path):
    """AMF 1.1 with one object per mesh (world space), one volume each."""
    import numpy as np
    import trimesh
    scene = trimesh.load(path, force='scene', process=False)
    lines = ['<?xml version="1.0" encoding="UTF-8"?>', '<amf unit="millimeter" version="1.1">',
             '  <metadata type="producer">meshmark scripts/make-format-fixtures.py</metadata>']
    for i, node in enumerate(scene.graph.nodes_geometry):
        transform, geom_name = scene.graph[node]
        geom = scene.geometry[geom_name]
        v = trimesh.transformations.transform_points(np.asarray(geom.vertices, dtype=np.float64), transform)
        lines.append(f'  <object id="{i}">')
        lines.append('    <mesh>')
        lines.append('      <vertices>')
        for x, y, z in v:
            # 9 significant digits: exact for the float32 the sources hold, 1e-9 off their world-space products.
            lines.append(f'        <vertex><coordinates><x>{x:.9g}</x><y>{y:.9g}</y><z>{z:.9g}</z></coordinates></vertex>')
        lines.append('      </vertices>')
        lines.append('      <volume>')
        for a, b, c in np.asarray(geom.faces):
            lines.append(f'        <triangle><v1>{a}</v1><v2>{b}</v2><v3>{c}</v3></triangle>')
        lines.append('      </volume>')
        lines.append('    </mesh>')
        lines.append('  </object>')
    lines.append('</amf>')
    return '\n'.join(lines) + '\n'


def amf_exports(path, stem, entries, zipped):
    text = amf_text(path)
    name = f'{stem}.meshmark.amf'
    dest = os.path.join(OUT, name)
    if zipped:
        # AMF allows a zip holding one .amf: the compressed form most writers offer.
        with zipfile.ZipFile(dest, 'w', zipfile.ZIP_DEFLATED) as z:
            info = zipfile.ZipInfo(f'{stem}.amf', date_time=(2026, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(info, text)
    else:
        with open(dest, 'w') as f:
            f.write(text)
    entries.append({'file': name, 'format': 'amf', 'generator': 'scripts/make-format-fixtures.py',
                    'how': 'AMF 1.1 in a zip' if zipped else 'AMF 1.1 text'})


def export(job, path, stem, work, entries, versions):
    """Writes one `<generator>.<kind>` job for the source at `path`."""
    if job.startswith('blender.'):
        blender_exports(path, stem, entries, [job.split('.', 1)[1]])
    elif job.startswith('assimp.'):
        assimp_exports(path, work, stem, entries, versions['assimp'], [job.split('.', 1)[1]])
    elif job == 'trimesh.dae':
        trimesh_dae(path, stem, entries)
    elif job == 'trimesh.3mf':
        trimesh_3mf(path, stem, entries)
    elif job.startswith('lib3mf'):
        lib3mf_exports(path, stem, entries, components='components' in job)
    elif job.startswith('meshmark.amf'):
        amf_exports(path, stem, entries, zipped=job.endswith('.zip'))
    else:
        sys.exit(f'unknown job {job}')


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument('--hostile-only', action='store_true', help='only the hostile files')
    args = parser.parse_args()
    os.makedirs(OUT, exist_ok=True)
    sys.path.insert(0, os.path.dirname(__file__))
    import hostile_formats  # noqa: E402  (beside this script)
    hostile_formats.write_all(os.path.join(OUT, 'hostile'))
    if args.hostile_only:
        return
    if not os.path.exists(CLI):
        sys.exit(f'{CLI} is missing: run `npm run build` first')
    for f in os.listdir(OUT):
        if f != 'README.md' and os.path.isfile(os.path.join(OUT, f)):
            os.remove(os.path.join(OUT, f))
    entries = []
    versions = {'assimp': assimp_version()}
    with tempfile.TemporaryDirectory() as work:
        marked = {name: mark(name, src, work) for name, src in SOURCES.items() if f'{name}.marked' in JOBS or name == 'spot'}
        for variant, jobs in JOBS.items():
            name = variant.split('.')[0]
            is_marked = variant.endswith('.marked')
            path = marked[name] if is_marked else os.path.join(MESHES, SOURCES[name]['file'])
            made = []
            for job in jobs:
                export(job, path, variant, work, made, versions)
            for e in made:
                e.update({'source': SOURCES[name]['file'], 'marked': is_marked,
                          'message': SOURCES[name]['message'] if is_marked else None})
            entries.extend(made)
        made = []
        stl_roundtrip(made, {'spot': to_stl(os.path.join(MESHES, 'spot.obj'), work, 'spot'),
                             'spot.marked': to_stl(marked['spot'], work, 'spot.marked')})
        for e in made:
            is_marked = e['file'].startswith('spot.marked')
            e.update({'source': 'spot.obj', 'marked': is_marked, 'message': 'spot23' if is_marked else None})
        entries.extend(made)
    for e in entries:
        e['bytes'] = os.path.getsize(os.path.join(OUT, e['file']))
    entries.sort(key=lambda e: e['file'])
    with open(os.path.join(OUT, 'manifest.json'), 'w') as f:
        json.dump({'key': KEY, 'files': entries}, f, indent=1)
        f.write('\n')
    print(f'{len(entries)} files in {OUT}, {sum(e["bytes"] for e in entries) / 1e6:.2f} MB')


if __name__ == '__main__':
    main()
