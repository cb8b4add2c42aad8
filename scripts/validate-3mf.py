"""Checks 3MF packages the way a slicer would meet them: the model part (named by _rels/.rels)
validated against the 3MF core specification's XML schema, then the package opened by lib3mf
(the 3MF Consortium's reference library), its mesh objects and vertex counts listed.

Usage: python scripts/validate-3mf.py [--strict] CORE.xsd FILE.3mf...  (in a venv with `lxml lib3mf==2.5.0`;
CORE.xsd is the schema of the core specification's appendix, saved to a file). Exits 1 when a
file fails either check.
"""

import re
import sys
import zipfile

from lxml import etree

import lib3mf

# The core schema imports the XML namespace's schema by URL; this small stand-in declares the
# one attribute it uses (xml:lang), so validation needs no network.
XML_XSD = b"""<xs:schema xmlns:xs="http://www.w3.org/2001/XMLSchema"
  targetNamespace="http://www.w3.org/XML/1998/namespace">
  <xs:attribute name="lang" type="xs:language"/>
</xs:schema>"""


class LocalXml(etree.Resolver):
    def resolve(self, url, pubid, context):
        if 'xml.xsd' in url:
            return self.resolve_string(XML_XSD, context)
        return None


def schema(path):
    parser = etree.XMLParser()
    parser.resolvers.add(LocalXml())
    # The schema writes 'any number' as maxOccurs="2147483647", past what libxml2 accepts.
    with open(path, 'rb') as f:
        text = f.read().replace(b'maxOccurs="2147483647"', b'maxOccurs="unbounded"')
    return etree.XMLSchema(etree.fromstring(text, parser))


def model_part(z):
    rels = z.read('_rels/.rels').decode('utf-8')
    m = re.search(r'Target="/?([^"]+)"[^>]*Type="[^"]*3dmodel"|Type="[^"]*3dmodel"[^>]*Target="/?([^"]+)"', rels)
    return next(g for g in m.groups() if g)


def check(xsd, path, strict):
    problems = []
    with zipfile.ZipFile(path) as z:
        part = model_part(z)
        doc = etree.fromstring(z.read(part), etree.XMLParser(resolve_entities=False, no_network=True))
    if not xsd.validate(doc):
        problems += [f'schema: line {e.line}: {e.message}' for e in xsd.error_log][:5]
    wrapper = lib3mf.get_wrapper()
    model = wrapper.CreateModel()
    reader = model.QueryReader('3mf')
    reader.SetStrictModeActive(strict)
    try:
        reader.ReadFromFile(path)
    except Exception as e:  # lib3mf raises its own ELib3MFException
        problems.append(f'lib3mf: {e}')
        return problems, ''
    warnings = [reader.GetWarning(i)[1] for i in range(reader.GetWarningCount())]
    notes = [f'lib3mf warning: {w}' for w in warnings]
    if strict:
        problems += notes
    meshes = model.GetMeshObjects()
    counts = []
    while meshes.MoveNext():
        counts.append(meshes.GetCurrentMeshObject().GetVertexCount())
    unit = model.GetUnit()
    summary = f'{part}, {len(counts)} mesh objects, vertices {counts}, unit {unit}'
    if notes and not strict:
        summary += f' ({len(notes)} lib3mf warnings: {notes[0]})'
    return problems, summary


def main():
    args = sys.argv[1:]
    strict = '--strict' in args
    args = [a for a in args if a != '--strict']
    xsd = schema(args[0])
    failed = 0
    for path in args[1:]:
        problems, summary = check(xsd, path, strict)
        print(f"{'FAIL' if problems else 'ok  '} {path}: {summary}")
        for p in problems:
            print(f'     {p}')
        failed += bool(problems)
    sys.exit(1 if failed else 0)


if __name__ == '__main__':
    main()
