// `npm start`: installs what is missing, builds, and serves the app on 127.0.0.1 with the sample
// model loaded, ready to mark. Vite preview serves the built dist/app; nothing is fetched from
// elsewhere at run time.

import { spawn } from 'node:child_process';
import { build } from './build.mjs';
import { setup } from './setup.mjs';
import { bin, childEnv, root } from './tools.mjs';

setup();
build();
console.log('\nmeshmark: open the address below in a browser (Ctrl+C stops the server).\n');
const server = spawn(bin('vite'), ['preview', '--host', '127.0.0.1', '--port', '4173'], {
  cwd: root,
  env: childEnv(),
  stdio: 'inherit',
});
for (const signal of ['SIGINT', 'SIGTERM']) process.on(signal, () => server.kill(signal));
server.on('exit', (code) => process.exit(code ?? 0));
