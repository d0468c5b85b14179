// The page of `fof serve`. It shows what the HTTP API says and sends the person's edits;
// valid values, validation, recognition and parameterization all come from the server
// (the TaskEditor), so the page and `fof task …` can never disagree.
import { DemoPlot } from "/static/plot.js";
import { WorkcellViewer } from "/static/viewer.js";

const $ = (id) => document.getElementById(id);
const el = (tag, attrs = {}, ...children) => {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attrs)) {
    if (key === "class") node.className = value;
    else if (key.startsWith("on")) node.addEventListener(key.slice(2), value);
    else if (key === "dataset") Object.assign(node.dataset, value);
    else if (value !== null && value !== undefined && value !== false) node.setAttribute(key, value === true ? "" : value);
  }
  for (const child of children.flat()) {
    if (child === null || child === undefined || child === false) continue;
    node.append(child instanceof Node ? child : document.createTextNode(String(child)));
  }
  return node;
};

const state = {
  task: null,          // the TaskState of the API
  skills: [],          // the palette
  selected: null,      // index of the step whose form is open
  form: null,          // {mode: "new"|"edit", index, skill}
  fieldMessages: {},   // parameter -> message of the last refused value
  run: null,           // the RunState
  demo: null,          // {file, index, info, skills: []}
  demoFiles: [],
};

// ---------------------------------------------------------------- API

class ApiError extends Error {
  constructor(status, body) {
    super(body && body.detail ? body.detail : `HTTP ${status}`);
    this.status = status;
    this.body = body || {};
  }
}

async function api(method, path, body, { raw = false, headers = {} } = {}) {
  const options = { method, headers: { ...headers } };
  if (body !== undefined) {
    if (raw) options.body = body;
    else {
      options.body = JSON.stringify(body);
      options.headers["Content-Type"] = "application/json";
    }
  }
  const response = await fetch(path, options);
  const text = await response.text();
  let data = null;
  try { data = text ? JSON.parse(text) : null; } catch { data = { detail: text }; }
  if (!response.ok) throw new ApiError(response.status, data);
  return data;
}

// An edit: sends the revision the page shows; a conflict (409) says so and offers a reload.
// Requests that change the task; their own `task` events must not look like another tab's.
const inflight = new Set();
function track(request) {
  inflight.add(request);
  request.catch(() => {}).finally(() => inflight.delete(request));
  return request;
}

async function edit(method, path, body = {}) {
  const request = track(api(method, path, { ...body, revision: state.task.revision }));
  try {
    const result = await request;
    const task = result && result.task ? result.task : result;
    setTask(task);
    return result;
  } catch (error) {
    if (error.status === 409) {
      showBanner(error.message, { reload: true });
      error.shown = true;
    }
    throw error;
  }
}

function showBanner(text, { reload = false, error = true } = {}) {
  $("banner-text").textContent = text;
  $("banner").classList.toggle("error", error);
  $("banner-reload").hidden = !reload;
  $("banner").hidden = false;
}
function hideBanner() { $("banner").hidden = true; }

// ---------------------------------------------------------------- task

function setTask(task) {
  state.task = task;
  renderTask();
}

async function loadTask() {
  setTask(await api("GET", "/api/task"));
}

function problemsOf(index) {
  return state.task.validation.problems.filter((p) => p.step === index);
}

function renderTask() {
  const task = state.task;
  $("task-name").textContent = task.label ? `${task.label} (${task.name})` : task.name;
  $("revision").textContent = `revision ${task.revision} · ${task.path}`;
  $("undo").disabled = !task.can_undo;
  $("redo").disabled = !task.can_redo;
  $("undo").title = task.can_undo ? `Undo: ${task.history[task.history.length - 1]}` : "Nothing to undo";
  const summary = $("validation-summary");
  summary.textContent = task.validation.ok ? "fits its world" : `${task.validation.problems.length} problem(s)`;
  summary.className = "badge " + (task.validation.ok ? "ok" : "bad");

  const list = $("steps");
  list.replaceChildren();
  task.steps.forEach((step) => list.append(renderStep(step)));
  if (!task.steps.length) list.append(el("li", { class: "muted" }, "No steps yet: add one from the skill palette or a demonstration."));

  const validation = $("validation");
  validation.replaceChildren(
    ...task.validation.problems.map((p) => el("div", { class: "problem" }, p.step === null ? p.message : `step ${p.step} (${p.skill})${p.parameter ? `, ${p.parameter}` : ""}: ${p.message}`)),
    ...task.validation.warnings.map((w) => el("div", { class: "warning" }, w)),
    ...(task.validation.shacl ? [el("pre", {}, task.validation.shacl)] : []),
  );
  if (state.form && state.form.mode === "edit" && state.form.index >= task.steps.length) closeForm();
  else if (state.form && state.form.mode === "edit") openForm(state.form);
  if (state.run) renderRunBadges();
}

function renderStep(step) {
  const problems = problemsOf(step.index);
  const runStep = state.run && state.run.steps.find((s) => s.index === step.index);
  const classes = ["step"];
  if (problems.length) classes.push("problem");
  if (step.origin) classes.push("demo");
  if (state.form && state.form.mode === "edit" && state.form.index === step.index) classes.push("selected");
  const count = state.task.steps.length;
  const item = el("li", { class: classes.join(" "), dataset: { index: step.index, skill: step.skill }, "data-testid": `step-${step.index}` },
    el("div", { class: "head" },
      el("span", { class: "idx" }, step.index),
      el("span", { class: "skill" }, step.skill),
      step.label ? el("span", { class: "muted" }, `— ${step.label}`) : null,
      runStep ? el("span", { class: `status ${runStep.state.replace(" ", "-")}`, "data-testid": `run-state-${step.index}` }, runStep.state) : null,
      el("span", { class: "actions" },
        el("button", { title: "Edit the parameters", onclick: () => openForm({ mode: "edit", index: step.index, skill: step.skill }) }, "edit"),
        el("button", { title: "Move up", disabled: step.index === 0, onclick: () => edit("POST", `/api/task/steps/${step.index}/move`, { to: step.index - 1 }).catch(report) }, "↑"),
        el("button", { title: "Move down", disabled: step.index === count - 1, onclick: () => edit("POST", `/api/task/steps/${step.index}/move`, { to: step.index + 1 }).catch(report) }, "↓"),
        el("button", { title: "Duplicate", onclick: () => edit("POST", `/api/task/steps/${step.index}/duplicate`).catch(report) }, "copy"),
        el("button", { title: "Delete", onclick: () => edit("DELETE", `/api/task/steps/${step.index}?revision=${state.task.revision}`, undefined).catch(report) }, "✕"),
      ),
    ),
    el("div", { class: "params" }, Object.entries(step.params).map(([name, v]) => el("span", {}, `${name} = ${v.text}`))),
    step.origin ? renderOrigin(step) : null,
    step.relation ? renderRelation(step) : null,
    ...problems.map((p) => el("div", { class: "message" }, p.parameter ? `${p.parameter}: ${p.message}` : p.message)),
    runStep && runStep.reason ? el("div", { class: "message" }, runStep.reason) : null,
  );
  acceptSkillDrop(item, () => step.index); // a skill dropped on a step goes before it
  return item;
}

// A palette skill dropped on `node` opens the form of a new step at `index()`.
function acceptSkillDrop(node, index) {
  node.addEventListener("dragover", (event) => { event.preventDefault(); node.classList.add("drop-target"); });
  node.addEventListener("dragleave", () => node.classList.remove("drop-target"));
  node.addEventListener("drop", (event) => {
    event.preventDefault();
    node.classList.remove("drop-target");
    const skill = event.dataTransfer.getData("text/x-fof-skill");
    if (skill) openForm({ mode: "new", index: index(), skill });
  });
}

function renderOrigin(step) {
  const o = step.origin;
  const alternatives = o.alternatives.filter((a) => a.skill !== step.skill);
  const select = el("select", { title: "Correct the recognition: make this step a ranked alternative", "data-testid": `relabel-${step.index}` },
    el("option", { value: "" }, "other skill…"),
    alternatives.map((a) => el("option", { value: a.skill }, `${a.skill} (${a.score.toFixed(2)})`)));
  select.addEventListener("change", () => {
    if (select.value) edit("POST", `/api/task/steps/${step.index}/relabel`, { skill: select.value }).catch(report);
  });
  return el("div", { class: "origin", "data-testid": `origin-${step.index}` },
    `from demonstration ${o.file} #${o.index}, samples ${o.start}–${o.end}, recognized as ${o.label}`,
    o.label !== step.skill && !o.edited ? ` → ${step.skill}, the best-ranked skill that fits the world here` : "",
    o.edited ? " (edited since) " : " ",
    alternatives.length ? select : null);
}

// A learned step's edge in the relation tree (thesis 6.3.1): its parent and translation.
function renderRelation(step) {
  const r = step.relation;
  const parent = r.parent === undefined || r.parent === null ? "the world origin" : `step ${r.parent}`;
  const t = r.translation.map((v) => (v * 1000).toFixed(0)).join(", ");
  return el("div", { class: "relation", "data-testid": `relation-${step.index}`, title: "Relation tree (thesis Algorithm 5): this step's goal relative to its parent's" },
    `relative to ${parent}: (${t}) mm`);
}

// ---------------------------------------------------------------- step form

function closeForm() {
  state.form = null;
  state.fieldMessages = {};
  $("step-form").hidden = true;
  $("step-form").replaceChildren();
  document.querySelectorAll(".step.selected").forEach((n) => n.classList.remove("selected"));
}

// The form of a step (existing, or about to be inserted at `index`): one field per
// parameter, each offering only what the API's options endpoint says is valid there.
async function openForm(form) {
  const opened = performance.now();
  const sameForm = state.form && state.form.mode === form.mode && state.form.index === form.index && state.form.skill === form.skill;
  if (!sameForm) state.fieldMessages = {};
  state.form = form;
  const declaration = state.skills.find((s) => s.name === form.skill);
  if (!declaration) { report(new Error(`unknown skill ${form.skill}`)); return; }
  const step = form.mode === "edit" ? state.task.steps[form.index] : null;
  const box = $("step-form");
  box.hidden = false;
  const title = form.mode === "edit" ? `Step ${form.index}: ${form.skill}` : `New ${form.skill} step at ${form.index}`;
  const fields = el("div", {});
  const labelInput = el("input", { type: "text", value: step && step.label ? step.label : "", placeholder: "label (optional)", "data-testid": "step-label" });
  box.replaceChildren(
    el("h3", {}, title),
    el("p", { class: "comment" }, declaration.comment),
    fields,
    el("div", { class: "field" }, el("label", {}, "Label"), labelInput),
    el("div", { class: "form-actions" },
      form.mode === "new"
        ? el("button", { class: "primary", "data-testid": "add-step", onclick: () => addStep(form, declaration, fields, labelInput) }, "Add step")
        : el("button", { onclick: () => saveLabel(form.index, labelInput.value) }, "Set label"),
      el("button", { onclick: closeForm }, "Close")),
  );
  document.querySelectorAll(".step").forEach((n) => n.classList.toggle("selected", form.mode === "edit" && Number(n.dataset.index) === form.index));
  const query = form.mode === "new" ? `?skill=${encodeURIComponent(form.skill)}` : "";
  const results = await Promise.all(declaration.parameters.map((p) =>
    api("GET", `/api/task/steps/${form.index}/options/${p.name}${query}`).catch((error) => ({ error, parameter: p.name }))));
  if (state.form !== form) return; // another form was opened meanwhile
  fields.replaceChildren(...declaration.parameters.map((p, i) => renderField(form, p, results[i], step)));
  // From opening the form to its valid values on the page (benchmarks/bench_web.py).
  performance.measure("fof-form", { start: opened, end: performance.now(), detail: form.skill });
}

function valueKey(value) {
  return typeof value === "object" && value !== null ? `ref:${value.from_step}:${value.output}` : String(value);
}

function renderField(form, parameter, options, step) {
  const wrap = el("div", { class: "field", dataset: { parameter: parameter.name }, "data-testid": `field-${parameter.name}` });
  const label = el("label", {}, `${parameter.label || parameter.name}${parameter.required ? " *" : ""}`,
    parameter.unit ? el("span", { class: "muted" }, ` [${parameter.unit}]`) : null);
  wrap.append(label, el("div", { class: "comment" }, parameter.comment));
  if (options.error) {
    wrap.append(el("div", { class: "field-message" }, options.error.message));
    return wrap;
  }
  let input;
  const current = options.current;
  if (options.type.includes(":")) {
    // An IRI parameter: the valid individuals and the outputs of earlier steps, nothing else.
    input = el("select", { name: parameter.name });
    input.append(el("option", { value: "" }, parameter.required ? "— choose —" : "— default —"));
    for (const value of options.values) {
      const text = options.labels[value] ? `${value} — ${options.labels[value]}` : value;
      input.append(el("option", { value: valueKey(value), dataset: { json: JSON.stringify(value) } }, text));
    }
    for (const ref of options.references) {
      input.append(el("option", { value: valueKey(ref), dataset: { json: JSON.stringify(ref) } }, `output ${ref.output} of step ${ref.from_step}`));
    }
    if (current !== null && current !== undefined) {
      const key = valueKey(current);
      if (![...input.options].some((o) => o.value === key)) {
        input.append(el("option", { value: key, dataset: { json: JSON.stringify(current) } }, `${typeof current === "object" ? `output ${current.output} of step ${current.from_step}` : current} (not valid here)`));
      }
      input.value = key;
    }
  } else if (options.type === "bool") {
    input = el("select", { name: parameter.name },
      el("option", { value: "", dataset: { json: "null" } }, `default (${options.default})`),
      el("option", { value: "true", dataset: { json: "true" } }, "true"),
      el("option", { value: "false", dataset: { json: "false" } }, "false"));
    if (current !== null && current !== undefined) input.value = String(current);
  } else {
    input = el("input", { type: "text", name: parameter.name, inputmode: options.type === "str" ? "text" : "decimal",
      placeholder: options.default !== null && options.default !== undefined ? `default ${options.default}` : "" });
    if (current !== null && current !== undefined) input.value = String(current);
  }
  input.dataset.testid = `input-${parameter.name}`;
  wrap.append(input);
  const message = el("div", { class: "field-message", "data-testid": `message-${parameter.name}` }, state.fieldMessages[parameter.name] || "");
  const problem = step && problemsOf(step.index).find((p) => p.parameter === parameter.name);
  if (problem && !state.fieldMessages[parameter.name]) message.textContent = problem.message;
  wrap.append(message);
  if (options.note) wrap.append(el("div", { class: "field-note" }, options.note));
  if (!options.checked && options.values.length && options.type.includes(":")) wrap.append(el("div", { class: "muted" }, "values filtered by the world; each is checked when set"));
  if (form.mode === "edit") {
    input.addEventListener("change", () => setParam(form.index, parameter, input, message));
  }
  return wrap;
}

function fieldValue(parameter, input) {
  if (input.tagName === "SELECT") {
    const option = input.selectedOptions[0];
    if (!option || option.value === "") return null;
    return JSON.parse(option.dataset.json);
  }
  const text = input.value.trim();
  return text === "" ? null : text; // literal text: the server reads it as the declared type
}

async function setParam(index, parameter, input, message) {
  const value = fieldValue(parameter, input);
  try {
    await edit("PUT", `/api/task/steps/${index}/params/${parameter.name}`, { value });
    delete state.fieldMessages[parameter.name];
  } catch (error) {
    if (error.status === 400) {
      // next to the field, the reason alone (the field says which step and parameter)
      const text = error.body.parameter === parameter.name && error.body.reason ? error.body.reason : error.message;
      state.fieldMessages[parameter.name] = text;
      message.textContent = text;
    } else report(error);
  }
}

async function addStep(form, declaration, fields, labelInput) {
  const params = {};
  for (const parameter of declaration.parameters) {
    const input = fields.querySelector(`[name="${parameter.name}"]`);
    if (!input) continue;
    const value = fieldValue(parameter, input);
    if (value !== null) params[parameter.name] = value;
  }
  const body = { skill: form.skill, params, label: labelInput.value.trim() || null };
  if (form.index < state.task.steps.length) body.at = form.index;
  try {
    await edit("POST", "/api/task/steps", body);
    closeForm();
  } catch (error) {
    if (error.status !== 400) { report(error); return; }
    const where = error.body.parameter;
    const target = where && fields.querySelector(`[data-testid="message-${where}"]`);
    if (target) target.textContent = error.body.reason || error.message;
    else showBanner(error.message);
  }
}

async function saveLabel(index, text) {
  await edit("PUT", `/api/task/steps/${index}/label`, { label: text.trim() || null }).catch(report);
}

// ---------------------------------------------------------------- palette

function renderPalette() {
  const list = $("palette");
  list.replaceChildren(...state.skills.map((skill) => {
    const parameters = skill.parameters.map((p) => `${p.name}${p.required ? "*" : ""}: ${p.type}${p.unit ? ` [${p.unit}]` : ""}`);
    const item = el("li", { draggable: "true", title: `${skill.comment}\n\nparameters: ${parameters.join(", ") || "none"}`, dataset: { skill: skill.name }, "data-testid": `palette-${skill.name}`,
      onclick: () => openForm({ mode: "new", index: state.task.steps.length, skill: skill.name }) },
      el("div", {}, el("strong", {}, skill.name)),
      el("div", { class: "kind" }, skill.label));
    item.addEventListener("dragstart", (event) => event.dataTransfer.setData("text/x-fof-skill", skill.name));
    return item;
  }));
  acceptSkillDrop($("drop-end"), () => state.task.steps.length);
}

// ---------------------------------------------------------------- workcell

let viewer = null;

async function loadWorkcell() {
  const data = await api("GET", "/api/workcell");
  const tree = (node) => el("li", {}, `${node.id}${node.label ? ` — ${node.label}` : ""}`, node.kind ? el("span", { class: "muted" }, ` (${node.kind})`) : null,
    node.children.length ? el("ul", {}, node.children.map(tree)) : null);
  $("frames").replaceChildren(el("ul", {}, tree(data.frames)));
  $("artifacts").replaceChildren(el("table", {},
    el("tr", {}, el("th", {}, "artifact"), el("th", {}, "design"), el("th", {}, "on")),
    data.artifacts.map((a) => el("tr", { title: a.label || "" }, el("td", {}, a.id), el("td", {}, a.design || ""), el("td", {}, a.parent || "")))));
  $("storages").replaceChildren(...data.storages.map((s) => el("table", {},
    el("tr", {}, el("th", { colspan: 2 }, `${s.id}${s.label ? ` — ${s.label}` : ""}`)),
    s.places.map((p) => el("tr", {}, el("td", {}, p.id), el("td", {}, p.occupied_by.join(", ") || "free"))))));
}

async function loadScene(run = false) {
  if (!viewer) return;
  try {
    const scene = await api("GET", run ? "/api/scene?run=1" : "/api/scene");
    viewer.setScene(scene, { keepCamera: run }); // a run keeps the person's view
  } catch (error) {
    $("scene-problem").hidden = false;
    $("scene-problem").textContent = `3D view: ${error.message}`;
  }
}

// ---------------------------------------------------------------- demonstrations

let plot = null;

function renderDemoFiles() {
  $("demo-files").replaceChildren(...state.demoFiles.map((f) => el("li", {},
    el("strong", {}, f.file), f.skipped.length ? el("span", { class: "muted" }, ` (${f.skipped.length} skipped)`) : null,
    el("ul", {}, f.demonstrations.map((d) => el("li", {},
      `#${d.index} ${d.label || (d.name || "").split(":").pop()} — ${d.samples} samples, ${d.duration.toFixed(1)} s, ${d.whole_task ? "whole task" : "single skill"}`,
      el("button", { "data-testid": `recognize-${f.id}-${d.index}`, onclick: () => recognize(f, d) }, "Recognize"))))),
  ));
}

async function uploadDemo(file) {
  try {
    const info = await api("POST", `/api/demonstrations?filename=${encodeURIComponent(file.name)}`, file, { raw: true, headers: { "Content-Type": "application/octet-stream" } });
    state.demoFiles.push(info);
    renderDemoFiles();
    if (info.demonstrations.length === 1) recognize(info, info.demonstrations[0]);
  } catch (error) { report(error); }
}

async function recordDemo() {
  const button = $("record");
  button.disabled = true;
  button.textContent = "Recording…";
  try {
    const info = await api("POST", "/api/demonstrations/record", { kind: $("record-kind").value, seed: Number($("record-seed").value) || 0 });
    state.demoFiles.push(info);
    renderDemoFiles();
    recognize(info, info.demonstrations[0]);
  } catch (error) { report(error); } finally {
    button.disabled = false;
    button.textContent = "Record";
  }
}

async function recognize(file, demo) {
  state.demo = { file: file.id, index: demo.index, info: demo, fileName: file.file, skills: [], done: false };
  $("demo-view").hidden = false;
  $("demo-title").textContent = `${file.file} #${demo.index}: recognizing…`;
  $("accept").disabled = true;
  plot.clear();
  plot.resize();
  renderRecognized();
  await api("POST", `/api/demonstrations/${file.id}/${demo.index}/recognize`, { speed: window.FOF_RECOGNITION_SPEED ?? 1.0 }).catch(report);
}

function onRecognition(event) {
  const demo = state.demo;
  if (!demo || event.file !== demo.file || event.index !== demo.index) return;
  if (event.error) { $("demo-title").textContent = `recognition failed: ${event.error}`; return; }
  // How late the update is after its first sample was due (benchmarks/bench_web.py reads it).
  if (event.due) (window.fofLatencies ||= []).push(Date.now() / 1000 - event.due);
  if (event.samples) plot.appendSamples(event.samples);
  for (const update of event.updates || []) {
    demo.skills = demo.skills.slice(0, update.first).concat(update.skills);
    plot.updateSkills(update.first, update.skills);
  }
  if (event.done) {
    demo.done = true;
    $("demo-title").textContent = `${demo.fileName} #${demo.index}: ${demo.skills.length} skill(s) recognized`;
    $("accept").disabled = false;
    api("GET", `/api/demonstrations/${demo.file}/${demo.index}/samples`).then((data) => plot.setSamples(data.samples)).catch(() => {});
  }
  renderRecognized();
}

function ranked(scores) {
  return Object.entries(scores || {}).sort((a, b) => b[1] - a[1]);
}

function renderRecognized() {
  const demo = state.demo;
  const list = $("recognized");
  list.replaceChildren(...(demo ? demo.skills : []).map((s, i) => el("li", { class: s.state, onclick: () => plot.select(i) },
    `${s.label} [${s.start}–${s.end}) ${s.state}`,
    ranked(s.scores).length ? el("span", { class: "muted" }, ` — ranked: ${ranked(s.scores).slice(0, 4).map(([k, v]) => `${k} ${v.toFixed(2)}`).join(", ")}`) : null)));
  // A single-skill demonstration may be taken as another skill than the recognized one.
  const choice = $("accept-skill");
  const contact = demo && demo.skills.find((s) => Object.keys(s.scores || {}).length);
  const names = contact ? ranked(contact.scores).map(([k]) => k) : [];
  choice.replaceChildren(el("option", { value: "" }, "recognized"), ...names.map((n) => el("option", { value: n }, n)));
  choice.disabled = !demo || demo.info.whole_task;
}

async function acceptDemo() {
  const demo = state.demo;
  const skill = $("accept-skill").value || null;
  try {
    const result = await edit("POST", `/api/demonstrations/${demo.file}/${demo.index}/accept`, { skill });
    showBanner(`added step(s) ${result.added.join(", ")} from ${demo.fileName} #${demo.index}`, { error: false });
  } catch (error) { if (error.status !== 409) report(error); }
}

// ---------------------------------------------------------------- runs

async function startRun() {
  try {
    const run = await api("POST", "/api/run", { revision: state.task.revision });
    setRun(run);
    selectTab("run-tab");
  } catch (error) {
    if (error.status === 409) showBanner(error.message, { reload: error.message.includes("another tab") });
    else report(error);
  }
}

function setRun(run) {
  state.run = run;
  const active = run.status === "starting" || run.status === "running";
  $("run").disabled = active;
  $("stop").disabled = !active;
  $("run-status").textContent = `Run ${run.run}: ${run.status}${run.message ? ` — ${run.message}` : ""}`;
  $("run-status").dataset.status = run.status;
  $("run-steps").replaceChildren(...run.steps.map((s) => el("li", {},
    el("span", { class: `status ${s.state.replace(" ", "-")}` }, s.state), ` step ${s.index} ${s.skill}${s.label ? ` — ${s.label}` : ""}`,
    s.duration !== null ? el("span", { class: "muted" }, ` (${s.duration.toFixed(1)} s robot time)`) : null,
    s.reason ? el("div", { class: "message" }, s.reason) : null,
    Object.keys(s.outputs).length ? el("div", { class: "muted" }, Object.entries(s.outputs).map(([k, v]) => `${k} = ${v}`).join(", ")) : null)));
  $("run-kb").hidden = active || !run.report;
  $("run-trace").textContent = run.report ? JSON.stringify(run.report, null, 2) : "";
  renderRunBadges();
}

function renderRunBadges() {
  if (!state.task) return;
  for (const node of document.querySelectorAll(".step")) {
    const index = Number(node.dataset.index);
    const runStep = state.run.steps.find((s) => s.index === index);
    let badge = node.querySelector(".status");
    if (!runStep) { if (badge) badge.remove(); continue; }
    if (!badge) {
      badge = el("span", { class: "status", "data-testid": `run-state-${index}` });
      node.querySelector(".skill").after(badge);
    }
    badge.className = `status ${runStep.state.replace(" ", "-")}`;
    badge.textContent = runStep.state;
  }
}

// ---------------------------------------------------------------- tabs, events, start

function selectTab(id) {
  for (const button of document.querySelectorAll(".tabs button")) button.classList.toggle("active", button.dataset.tab === id);
  for (const body of document.querySelectorAll(".tab-body")) body.hidden = body.id !== id;
  if (id === "workcell" && viewer) viewer.resize();
  if (id === "demos" && plot) plot.resize();
}

function report(error) {
  if (error.shown) return; // said already (a conflict, with its reload button)
  console.error(error);
  showBanner(error.message || String(error));
}

function listen() {
  const source = new EventSource("/api/events");
  source.addEventListener("task", async (event) => {
    const data = JSON.parse(event.data);
    // Our own edit's event may come before its response: let those land first.
    await Promise.allSettled([...inflight]);
    if (state.task && data.revision > state.task.revision) {
      // Someone else changed the task (another tab): show theirs, and say so.
      await loadTask();
      showBanner(`The task was changed elsewhere (now revision ${data.revision}); this page shows the current task.`, { error: false });
    }
  });
  source.addEventListener("run", (event) => setRun(JSON.parse(event.data)));
  source.addEventListener("scene", () => loadScene(true));
  source.addEventListener("poses", (event) => { if (viewer) viewer.updatePoses(JSON.parse(event.data).poses); });
  source.addEventListener("recognition", (event) => onRecognition(JSON.parse(event.data)));
  window.fofEvents = source; // tests wait for the stream to be open
}

async function loadFiles() {
  const data = await api("GET", "/api/task/files");
  const select = $("open-file");
  select.replaceChildren(el("option", { value: "" }, "Open…"), ...data.files.map((f) => el("option", { value: f, selected: f === data.current }, f)));
}

async function start() {
  $("banner-close").addEventListener("click", hideBanner);
  // After a conflict: read the task file again (it may have been edited outside), then
  // show it. A file that no longer reads as a task says why and keeps this page as it is.
  $("banner-reload").addEventListener("click", () =>
    api("POST", "/api/task/reload").then(() => window.location.reload()).catch(report));
  $("undo").addEventListener("click", () => edit("POST", "/api/task/undo").catch(report));
  $("redo").addEventListener("click", () => edit("POST", "/api/task/redo").catch(report));
  $("check").addEventListener("click", async () => {
    $("check").disabled = true;
    try { setTask(await api("GET", "/api/task?shacl=true")); } catch (error) { report(error); } finally { $("check").disabled = false; }
  });
  $("save-as").addEventListener("click", async () => {
    const path = window.prompt("Save the task in the workspace as (.yaml or .ttl):", `${state.task.name}-copy.yaml`);
    if (!path) return;
    try { setTask(await track(api("POST", "/api/task/save-as", { path, revision: state.task.revision }))); loadFiles(); } catch (error) { report(error); }
  });
  $("open-file").addEventListener("change", async (event) => {
    const path = event.target.value;
    if (!path) return;
    try { setTask(await track(api("POST", "/api/task/open", { path }))); closeForm(); } catch (error) { report(error); }
  });
  $("run").addEventListener("click", startRun);
  $("stop").addEventListener("click", () => api("POST", "/api/run/stop").then(setRun).catch(report));
  for (const button of document.querySelectorAll(".tabs button")) button.addEventListener("click", () => selectTab(button.dataset.tab));
  $("demo-upload").addEventListener("change", (event) => { const file = event.target.files[0]; if (file) uploadDemo(file); event.target.value = ""; });
  $("record").addEventListener("click", recordDemo);
  $("accept").addEventListener("click", acceptDemo);

  plot = new DemoPlot($("demo-plot"));
  plot.onSelect((index) => {
    const items = $("recognized").children;
    for (let i = 0; i < items.length; i++) items[i].style.fontWeight = i === index ? "bold" : "";
  });
  viewer = new WorkcellViewer($("scene"));
  if (!viewer.available) { $("scene-problem").hidden = false; $("scene-problem").textContent = viewer.problem; }
  window.addEventListener("resize", () => { if (viewer) viewer.resize(); if (plot) plot.resize(); });

  listen();
  const [skills, task, recordings, demoFiles, run] = await Promise.all([
    api("GET", "/api/skills"), api("GET", "/api/task"), api("GET", "/api/demonstrations/recordings"),
    api("GET", "/api/demonstrations"), api("GET", "/api/run")]);
  state.skills = skills;
  state.demoFiles = demoFiles;
  renderPalette();
  setTask(task);
  renderDemoFiles();
  $("record-kind").replaceChildren(...Object.entries(recordings).map(([k, v]) => el("option", { value: k, title: v }, k)));
  if (run.status !== "idle") setRun(run);
  document.body.dataset.ready = "true";
  performance.mark("fof-ready"); // first load: navigation start to a usable page
  // The heavier views come after the page is usable.
  loadWorkcell().catch(report);
  loadFiles().catch(report);
  loadScene().then(() => { if (viewer) viewer.resize(); performance.mark("fof-scene"); });
}

start().catch(report);
