// The viewer's page: one WebSocket to the viewer component (ws://<page's host>/ws), whose JSON
// messages (hello, frame, history, voxels; docs/components/viewer.md) drive the 3D view and the
// panel. In a replay the page sends {cmd: play | pause | seek}. window.viewerState counts what
// arrived, for tests.
import { View } from './scene3d.js';
import { Panel } from './panel.js';

const view = new View(document.getElementById('view'));
const panel = new Panel();
const state = { messages: 0, frames: 0, voxels: 0, hello: null, last: null, rendered: 0 };
window.viewerState = state;

const conn = document.getElementById('conn');
const replayBox = document.getElementById('replay');
const playButton = document.getElementById('play');
const slider = document.getElementById('slider');
let socket = null;
let sliding = false;

function setHistory(h) {
  panel.setHistory(h);
  view.tipPath.clear();
  view.refPath.clear();
  for (let i = 0; i < h.t.length; i++) {
    view.tipPath.push(h.tip.slice(3 * i, 3 * i + 3));
    view.refPath.push(h.ref.slice(3 * i, 3 * i + 3));
  }
}

function onHello(m) {
  state.hello = m;
  document.getElementById('title').textContent = `${m.graph} — ${m.mode}`;
  view.dSafe = m.d_safe;
  view.dLim = m.d_lim;
  panel.setThresholds(m.d_safe, m.d_lim);
  view.setObstacles(m.obstacles);
  view.voxels.apply(m.voxels);
  setHistory(m.history);
  replayBox.style.display = m.mode === 'replay' ? 'block' : 'none';
}

function onFrame(m) {
  state.frames++;
  state.last = m;
  view.setArm(m.arm);
  view.setWitnesses(m.wit);
  view.moveObstacles(m.movers);
  if (m.arm) view.tipPath.push(m.arm.tip);
  if (m.ref) view.refPath.push(m.ref);
  panel.update(m);
  if (m.replay) {
    playButton.textContent = m.replay.playing ? 'pause' : 'play';
    document.getElementById('replay-t').textContent = `${m.replay.t.toFixed(2)} / ${m.replay.t_end.toFixed(2)} s`;
    if (!sliding) slider.value = String(Math.round(1000 * m.replay.t / Math.max(m.replay.t_end, 1e-9)));
  }
}

function connect() {
  socket = new WebSocket(`ws://${location.host}/ws`);
  socket.onopen = () => { conn.textContent = 'connected'; };
  socket.onclose = () => { conn.textContent = 'disconnected: retrying'; setTimeout(connect, 1000); };
  socket.onmessage = (event) => {
    state.messages++;
    const m = JSON.parse(event.data);
    if (m.type === 'hello') onHello(m);
    else if (m.type === 'frame') onFrame(m);
    else if (m.type === 'history') setHistory(m);
    else if (m.type === 'voxels') { state.voxels++; view.voxels.apply(m); }
  };
}

function send(cmd) { if (socket && socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify(cmd)); }

playButton.onclick = () => send({ cmd: state.last && state.last.replay && state.last.replay.playing ? 'pause' : 'play' });
slider.oninput = () => { sliding = true; };
slider.onchange = () => {
  sliding = false;
  const end = state.last && state.last.replay ? state.last.replay.t_end : 0;
  send({ cmd: 'seek', t: (Number(slider.value) / 1000) * end });
};
document.getElementById('show-obstacles').onchange = (e) => { view.obstacles.visible = e.target.checked; };
document.getElementById('show-voxels').onchange = (e) => view.voxels.setVisible(e.target.checked);
window.viewerSend = send;

function animate() {
  view.render();
  panel.draw();
  state.rendered++;
  requestAnimationFrame(animate);
}
connect();
animate();
