// The app's pure parts, in Node: strength wording, file sets, the OBJ reader and STL welding of
// the display worker, displacement, the heat-map scale, the robustness plan and plot, and the
// verdict figures.

import { describe, expect, it } from 'vitest';
import type { ExtractReport } from '../../web/lib/index.js';
import { displacementPercent, percentile } from '../../web/app/displacement.js';
import { baseName, modelSet } from '../../web/app/files.js';
import { rampColor, STOPS } from '../../web/app/heatmap.js';
import { parseObjArrays, weld } from '../../web/app/mesh-parse.js';
import { describePlot, plotSvg, survival } from '../../web/app/plot.js';
import { defaultPlan, planLevels, remaining } from '../../web/app/robustness.js';
import { strengthWords } from '../../web/app/strength.js';
import { figures } from '../../web/app/words.js';

const file = (name: string) => new File([new Uint8Array([1])], name);

describe('strengthWords', () => {
  it('says the distortion in % and model units, and how robust it is', () => {
    const words = strengthWords(0.008, 2);
    expect(words.distortion).toBe(
      'Moves vertices by 0.008 % of the bounding-box diagonal (RMS), about 1.6e-4 model units on this model.',
    );
    expect(words.robustness).toMatch(/^The default/);
    expect(strengthWords(0.002).robustness).toMatch(/^Gentle/);
    expect(strengthWords(0.008, 1, 2930).robustness).toMatch(
      /only 2,930 vertices.*raise the strength/,
    );
    expect(strengthWords(0.008, 1, 35947).robustness).not.toMatch(/only/);
    expect(strengthWords(0.05).robustness).toMatch(/^Strongest/);
  });
});

describe('modelSet', () => {
  it('picks the model among dropped files and keeps the rest by base name', () => {
    const set = modelSet([file('truck.bin'), file('tex.png'), file('truck.gltf')]);
    expect(set.main.name).toBe('truck.gltf');
    expect([...set.resources.keys()].sort()).toEqual(['tex.png', 'truck.bin']);
    expect(modelSet([file('a.mtl'), file('a.obj')]).main.name).toBe('a.obj');
  });
  it('says in words when none is a model', () => {
    expect(() => modelSet([file('notes.txt')])).toThrow(/^notes\.txt: not a model file/);
  });
  it('reduces a referenced path to the dropped file name', () => {
    expect(baseName('textures/My%20Tex.png?x=1')).toBe('My Tex.png');
  });
});

describe('the display reader', () => {
  it('reads OBJ vertices in file order and fans polygons, with relative indices', () => {
    const mesh = parseObjArrays('v 0 0 0\nvt 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1/1 2/1 3/1 -1\n');
    expect([...mesh.position]).toEqual([0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0]);
    expect([...(mesh.index ?? [])]).toEqual([0, 1, 2, 0, 2, 3]);
  });
  it('names a face that refers to a missing vertex', () => {
    expect(() => parseObjArrays('v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n')).toThrow(
      /^face 1 refers to vertex 99/,
    );
  });
  it('welds soup corners at the same position', () => {
    const soup = new Float32Array([0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0]);
    const mesh = weld(soup);
    expect(mesh.position.length).toBe(12);
    expect([...(mesh.index ?? [])]).toEqual([0, 1, 2, 1, 3, 2]);
  });
});

describe('displacement and the heat-map scale', () => {
  it('measures each vertex in % of the diagonal', () => {
    expect([...displacementPercent([0, 0, 0, 1, 1, 1], [0, 0, 0.5, 1, 1, 1], 10)]).toEqual([5, 0]);
    expect(() => displacementPercent([0, 0, 0], [], 1)).toThrow(/different vertex counts/);
    expect(percentile([new Float32Array([4, 1]), new Float32Array([3, 2])], 0.5)).toBe(3);
    expect(percentile([], 0.99)).toBe(0);
  });
  it('runs from the first colour stop to the last', () => {
    expect(`#${rampColor(0).getHexString()}`).toBe(STOPS[0]);
    expect(`#${rampColor(1).getHexString()}`).toBe(STOPS.at(-1));
    expect(`#${rampColor(Number.NaN).getHexString()}`).toBe(STOPS[0]);
  });
});

describe('the robustness plan and plot', () => {
  it('runs the mild and the middle level when quick, the middle one when quickest', () => {
    expect(planLevels([0.05, 0.1, 0.3, 0.5], 'quick')).toEqual([0.05, 0.3]);
    expect(planLevels([11, 10, 9, 8, 7], 'one')).toEqual([9]);
    expect(planLevels([10, 30, 50], 'all')).toEqual([10, 30, 50]);
  });
  it('starts with one level per attack when two would take over a minute', () => {
    expect(defaultPlan(1, 5)).toBe('quick');
    expect(defaultPlan(6, 5)).toBe('quick');
    expect(defaultPlan(10, 5)).toBe('one');
  });
  it('estimates the time left from the steps done', () => {
    expect(remaining(0, 4, 0)).toBe('');
    expect(remaining(1, 4, 10_000)).toBe(' (about 30 s left)');
    expect(remaining(1, 13, 10_000)).toBe(' (about 2 min left)');
  });
  it('draws a marker per result, hollow where the mark was not detected', () => {
    const series = [
      {
        label: 'with the original',
        className: 'informed',
        points: [
          { level: '5', bitErrors: 0, detected: true },
          { level: '30', bitErrors: 20, detected: false },
          { level: '50' },
        ],
      },
    ];
    const svg = plotSvg(series, 'iterations');
    expect(svg.match(/<circle/g)).toHaveLength(2);
    expect(svg).toContain('fill-opacity="0"');
    expect(svg).toContain('<polyline');
    expect(survival(series[0]!)).toBe('found up to 5, lost at 30');
    expect(survival({ ...series[0]!, points: [{ level: '5', detected: false }] })).toBe(
      'lost already at 5',
    );
    expect(survival({ ...series[0]!, points: [{ level: '5', detected: true }] })).toBe(
      'found at every level run (up to 5)',
    );
    expect(describePlot(series, 'iterations')).toBe(
      'with the original: bit errors 0 at 5 iterations, 20 at 30 iterations (not detected)',
    );
  });
});

describe('the verdict figures', () => {
  const base = {
    payload: 'd4e1061579482ed2',
    message: null,
    pValue: 0.6,
    evidence: 'blind',
    scheme: 'robust',
    carriers: 240,
    erasedBits: 0,
  } as const;
  it('call an unmarked read noise and say what chance gives', () => {
    const rows = new Map(figures({ ...base, detected: false, bitErrors: 33 }, 'buyer42'));
    expect(rows.get('Message read')).toBe('none: the bits read (d4e1061579482ed2) are noise');
    expect(rows.get('Bit errors')).toBe(
      '33 of 64 bits differ from “buyer42” (a model without the mark gets about 32)',
    );
    expect(rows.get('Chance that an unmarked model scores this well')).toBe('60 % (p = 0.60)');
  });
  it('add the registration figures of an informed read', () => {
    const report = {
      ...base,
      evidence: 'informed',
      detected: true,
      message: 'hi',
    } as ExtractReport;
    const rows = new Map(
      figures({ ...report, registrationRmsPercent: 0.0063, overlap: 1 } as ExtractReport, ''),
    );
    expect(rows.get('Registration error')).toBe('0.0063 % of the diagonal');
    expect(rows.get('Overlap with the original')).toBe('100 %');
    expect(rows.get('Bit errors')).toBe('enter the expected owner text to count them');
  });
});
