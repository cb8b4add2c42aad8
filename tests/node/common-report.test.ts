// The verification report both fronts write (web/common/report.ts), in Node: SHA-256 through
// WebCrypto, every parameter but the passphrase, the file names of the app's downloads, and an
// HTML page with every text escaped, nothing to load, and every traced recipient's figures.

import { describe, expect, it } from 'vitest';
import {
  reportHtml,
  reportName,
  reportText,
  sha256,
  verificationReport,
  type CheckResult,
} from '../../web/common/report.js';

const verdict = { found: true, headline: 'h', detail: 'd' };

describe('the verification report', () => {
  it('hashes with SHA-256 and records everything but the passphrase', async () => {
    expect(await sha256(new TextEncoder().encode('abc'))).toBe(
      'ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad',
    );
    const result = { detected: true, evidence: 'blind', scheme: 'robust' } as CheckResult;
    const report = verificationReport({
      tool: 'meshmark browser app',
      files: { suspect: { name: 's.obj', bytes: 3, sha256: 'x' } },
      coreVersion: '0.1.0',
      verdict,
      result,
      now: new Date(0),
    });
    expect(report.createdAt).toBe('1970-01-01T00:00:00.000Z');
    expect(report.parameters).toEqual({
      evidence: 'blind',
      scheme: 'robust',
      passphrase: 'given, not recorded',
    });
    expect(Object.keys(report)).toEqual([
      'tool',
      'coreVersion',
      'createdAt',
      'files',
      'parameters',
      'verdict',
      'result',
    ]);
    expect(reportText(report, 'json')).toBe(`${JSON.stringify(report, null, 2)}\n`);
    expect(reportName('found.online.obj')).toBe('found.online.verification.json');
    expect(reportName('a.obj', 'html')).toBe('a.verification.html');
  });

  it('writes an HTML page with every text escaped and nothing to load', () => {
    const html = reportHtml(
      verificationReport({
        tool: 'meshmark command line',
        files: {
          suspect: { name: '<img src=x>.obj', bytes: 3, sha256: 'ab12' },
          buffers: [{ name: 'scene.bin', bytes: 9, sha256: 'cd34' }],
          recipients: { name: 'buyers.csv', bytes: 20, sha256: 'ef56' },
        },
        coreVersion: '0.1.0',
        verdict: { found: false, headline: '<script>alert(1)</script>', detail: 'd' },
        result: {
          detected: false,
          evidence: 'blind',
          scheme: 'robust',
          pValue: 0.5,
          trace: {
            evidence: 'blind',
            recipients: 2,
            falseAccusationBound: 1e-6,
            named: ['<b>alice</b>'],
            results: [
              {
                id: '<b>alice</b>',
                payload: '0123456789abcdef',
                derived: true,
                score: 60.5,
                pValue: 1e-12,
                log10PValue: -12,
                listPValue: 2e-12,
                named: true,
              },
              {
                id: 'bob',
                payload: 'fedcba9876543210',
                derived: false,
                score: 3.25,
                pValue: 0.3,
                log10PValue: -0.52,
                listPValue: 0.6,
                named: false,
              },
            ],
            warnings: ['1 of 2 recipients carry a message of their own'],
          },
        } as CheckResult,
      }),
    );
    expect(html).toMatch(/^<!doctype html>/);
    expect(html).toContain('&lt;script&gt;alert(1)&lt;/script&gt;');
    expect(html).not.toMatch(/<script|<img|<link|<iframe/);
    expect(html).toContain('&lt;img src=x&gt;.obj');
    for (const hash of ['ab12', 'cd34', 'ef56']) expect(html).toContain(hash);
    // Every recipient in the table: id, score, p-value, over the list, verdict; and the bound.
    expect(html).toContain(
      '<tr><td>&lt;b&gt;alice&lt;/b&gt;</td><td>60.50</td><td>1e-12</td><td>2e-12</td><td>named</td></tr>',
    );
    expect(html).toContain(
      '<tr><td>bob</td><td>3.250</td><td>0.3</td><td>0.6</td><td>not named</td></tr>',
    );
    expect(html).toContain(
      '<th scope="row">Bound on naming any innocent on the list</th><td>0.000001</td>',
    );
    expect(html).toContain('carry a message of their own');
  });
});
