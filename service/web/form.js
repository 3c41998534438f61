// The form, generated from the service's OpenAPI document at run time: every field, its label,
// its unit, its bounds and its choices come from the request schemas, so the form follows the
// API (a new film model, a new field) without a change here.

const HUMAN = { rpm: "rpm", hz: "Hz" };

function resolve(doc, schema) {
  let found = schema;
  while (found && found.$ref) {
    found = found.$ref.slice(2).split("/").reduce((node, key) => node[key], doc);
  }
  return found;
}

// A request field's default: the document states it as "x-default" (service/schemas/common.py).
export const fieldDefault = (property) => property["x-default"];

// What a property is: a number, an integer, a choice, text, an object, or one of variants.
function describe(doc, raw) {
  const outer = resolve(doc, raw);
  let inner = outer;
  let nullable = false;
  if (outer.anyOf) {
    const rest = outer.anyOf.filter((option) => option.type !== "null");
    nullable = rest.length < outer.anyOf.length;
    inner = rest.length === 1 ? resolve(doc, rest[0]) : { oneOf: rest };
  }
  const meta = { nullable, title: outer.title, description: outer.description, default: fieldDefault(outer) };
  if (inner.oneOf && !inner.properties) {
    return { ...meta, kind: "variants", variants: inner.oneOf.map((option) => resolve(doc, option)) };
  }
  if (inner.const !== undefined) return { ...meta, kind: "const", value: inner.const };
  if (inner.enum) return { ...meta, kind: "choice", choices: inner.enum };
  if (inner.properties) return { ...meta, kind: "object", schema: inner };
  // a list or free-form object has no fixed fields: it is edited as JSON text
  const kinds = { number: "number", integer: "integer", boolean: "boolean", array: "json", object: "json" };
  const kind = kinds[inner.type] ?? "text";
  return { ...meta, kind, minimum: inner.minimum, maximum: inner.maximum };
}

export function getAt(root, path) {
  return path.reduce((node, key) => (node == null ? undefined : node[key]), root);
}

function setAt(root, path, value) {
  const parent = getAt(root, path.slice(0, -1));
  const key = path[path.length - 1];
  if (value === undefined) delete parent[key];
  else parent[key] = value;
}

function words(text) {
  return text.replace(/_/g, " ").replace(/^./, (first) => first.toUpperCase());
}

// The label: the description's head when it names the unit ("Disk mass m [kg]"), else the
// field's name; the rest of the description becomes the hint.
function labelParts(key, info) {
  const description = info.description ?? "";
  const cut = description.search(/: |; |\. /);
  const head = cut < 0 ? description : description.slice(0, cut);
  if (head.includes("[")) return { label: head, rest: cut < 0 ? "" : description.slice(cut + 2) };
  const unit = Object.entries(HUMAN).find(([suffix]) => key.endsWith(`_${suffix}`));
  const name = unit ? `${words(key.slice(0, -unit[0].length - 1))} [${unit[1]}]` : words(key);
  return { label: name, rest: description };
}

function bounds(info) {
  const parts = [];
  if (info.minimum !== undefined) parts.push(`≥ ${info.minimum}`);
  if (info.maximum !== undefined) parts.push(`≤ ${info.maximum}`);
  if (info.kind === "json") parts.push("JSON, e.g. [1, 2] or [\"a\", \"b\"]");
  if (info.nullable) parts.push("may be left empty");
  return parts.join(", ");
}

function fieldId(path) {
  return `f-${path.join("-")}`;
}

export function errorId(path) {
  return `err-${path.join("-")}`;
}

function element(tag, attributes = {}, text = "") {
  const node = document.createElement(tag);
  for (const [name, value] of Object.entries(attributes)) {
    if (value !== undefined && value !== null) node.setAttribute(name, value);
  }
  if (text) node.textContent = text;
  return node;
}

function parse(info, raw) {
  if (raw === "") return info.nullable ? null : undefined;
  if (info.kind === "number" || info.kind === "integer") return Number(raw);
  if (info.kind === "json") return JSON.parse(raw);
  return raw;
}

function control(info, path, value, ctx) {
  const attributes = { id: fieldId(path), "data-path": path.join("."), "aria-describedby": `${errorId(path)} ${fieldId(path)}-hint` };
  if (info.kind === "choice") {
    const select = element("select", attributes);
    const choices = info.nullable || value === undefined ? ["", ...info.choices] : info.choices;
    for (const choice of choices) select.append(element("option", { value: choice }, choice || "—"));
    select.value = value ?? "";
    return select;
  }
  if (info.kind === "boolean") {
    const box = element("input", { ...attributes, type: "checkbox" });
    box.checked = Boolean(value ?? info.default);
    return box;
  }
  if (info.kind === "json") {
    const text = element("textarea", { ...attributes, rows: 4, spellcheck: "false" });
    text.value = value === undefined ? "" : JSON.stringify(value);
    return text;
  }
  const numeric = info.kind === "number" || info.kind === "integer";
  const suggestions = ctx.suggestions[path[path.length - 1]];
  const input = element("input", {
    ...attributes,
    type: numeric ? "number" : "text",
    step: info.kind === "integer" ? "1" : numeric ? "any" : undefined,
    min: info.minimum,
    max: info.maximum,
    list: suggestions ? `${fieldId(path)}-list` : undefined,
    placeholder: info.default !== undefined ? `default ${info.default}` : undefined,
  });
  input.value = value ?? "";
  return input;
}

function leaf(container, info, key, path, root, ctx) {
  const { label, rest } = labelParts(key, info);
  const box = element("div", { class: "field" });
  const input = control(info, path, getAt(root, path), ctx);
  box.append(element("label", { for: input.id }, label), input);
  const suggestions = ctx.suggestions[key];
  if (suggestions) {
    const list = element("datalist", { id: `${fieldId(path)}-list` });
    for (const option of suggestions) list.append(element("option", { value: option }));
    box.append(list);
  }
  box.append(element("p", { class: "hint", id: `${fieldId(path)}-hint` }, [bounds(info), rest].filter(Boolean).join(" · ")));
  box.append(element("p", { class: "error", id: errorId(path), role: "alert" }));
  input.addEventListener("change", () => {
    const error = document.getElementById(errorId(path));
    try {
      setAt(root, path, info.kind === "boolean" ? input.checked : parse(info, input.value));
      error.textContent = "";
    } catch (problem) {
      error.textContent = `Not valid JSON: ${problem.message}`;
    }
    ctx.onChange();
  });
  container.append(box);
}

// The variant a value is: its keys all known, its required keys given, its constants equal.
function variantOf(info, value) {
  if (value == null) return info.nullable ? -1 : 0;
  const fits = info.variants.findIndex((variant) =>
    Object.entries(value).every(([key, given]) => key in variant.properties
      && (variant.properties[key].const === undefined || variant.properties[key].const === given))
      && (variant.required ?? []).every((key) => key in value));
  return Math.max(fits, 0);
}

function variantLabel(variant) {
  return (variant.description ?? variant.title).split(/[:.]/)[0];
}

// A new value for variant `index`: its constants set, the fields it shares with `old` kept.
function switchVariant(info, index, old) {
  if (index < 0) return null;
  const fresh = {};
  for (const [key, raw] of Object.entries(info.variants[index].properties)) {
    if (raw.const !== undefined) fresh[key] = raw.const;
    else if (old && old[key] !== undefined) fresh[key] = old[key];
  }
  return fresh;
}

function variants(container, info, key, path, root, ctx) {
  const set = element("fieldset", { class: "variants" });
  set.append(element("legend", {}, words(key)));
  const chooserPath = [...path, "(variant)"];
  const select = element("select", { id: fieldId(chooserPath), "data-path": path.join(".") });
  const options = info.nullable ? [[-1, "none"]] : [];
  info.variants.forEach((variant, index) => options.push([index, variantLabel(variant)]));
  for (const [index, text] of options) select.append(element("option", { value: index }, text));
  // the user's last choice here, else the variant the value is (a fresh value may fit several)
  const chosen = ctx.chosen[path.join(".")] ?? variantOf(info, getAt(root, path));
  select.value = String(chosen);
  const chooser = element("div", { class: "field" });
  chooser.append(element("label", { for: select.id }, `${words(key)}: kind`), select);
  if (info.description) chooser.append(element("p", { class: "hint" }, info.description));
  chooser.append(element("p", { class: "error", id: errorId(path), role: "alert" }));
  set.append(chooser);
  if (chosen >= 0 && getAt(root, path) != null) {
    fields(set, ctx.doc, info.variants[chosen], root, path, ctx);
  }
  select.addEventListener("change", () => {
    ctx.chosen[path.join(".")] = Number(select.value);
    setAt(root, path, switchVariant(info, Number(select.value), getAt(root, path)));
    ctx.onChange();
    ctx.rebuild();
  });
  container.append(set);
}

// The fields of object `schema` for the value at `path` in `root` (only `keys`, if given).
export function fields(container, doc, schema, root, path, ctx, keys) {
  const full = { suggestions: {}, chosen: {}, ...ctx, doc };
  for (const [key, raw] of Object.entries(schema.properties)) {
    if (keys && !keys.includes(key)) continue;
    const info = describe(doc, raw);
    const here = [...path, key];
    if (info.kind === "const") continue;
    if (info.kind === "variants") variants(container, info, key, here, root, full);
    else if (info.kind === "object") objectSet(container, info, key, here, root, full);
    else leaf(container, info, key, here, root, full);
  }
}

function objectSet(container, info, key, path, root, ctx) {
  if (getAt(root, path) == null) setAt(root, path, {});
  const set = element("fieldset");
  set.append(element("legend", {}, words(key)));
  set.append(element("p", { class: "error", id: errorId(path), role: "alert" }));
  fields(set, ctx.doc, info.schema, root, path, ctx);
  container.append(set);
}
