// Decodes the CDR bytes our generated code produced for every message type with
// @foxglove/rosmsg2-serialization, using ROS 2's own definitions of the standard messages
// (@foxglove/rosmsg-msgs-common, ros2humble and ros2jazzy) and our .msg files for
// nextview_msgs, and checks that every field comes back equal to what was written.
// Usage: node wire_check.mjs FIXTURE_DIR IDL_DIR
import { readFileSync, readdirSync } from "node:fs";
import { join } from "node:path";
import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";
import { ros2humble, ros2jazzy } from "@foxglove/rosmsg-msgs-common";

const [fixtureDir, idlDir] = process.argv.slice(2);
if (!fixtureDir || !idlDir) {
  console.error("usage: node wire_check.mjs FIXTURE_DIR IDL_DIR");
  process.exit(2);
}

// nextview_msgs, from our .msg files, as one ROS-style concatenated definition per root.
const ownPackage = "nextview_msgs";
const ownTexts = {};
for (const file of readdirSync(join(idlDir, ownPackage, "msg"))) {
  if (file.endsWith(".msg")) ownTexts[file.slice(0, -4)] = readFileSync(join(idlDir, ownPackage, "msg", file), "utf8");
}
function ownDefinitions(rootName, distro) {
  let text = ownTexts[rootName];
  for (const [name, body] of Object.entries(ownTexts)) {
    if (name !== rootName) text += `\n================================================================================\nMSG: ${ownPackage}/${name}\n${body}`;
  }
  // Our own type fixup: same-package short names (ClassProbability) -> nextview_msgs/...;
  // other packages' types resolve against ROS 2's definitions appended below.
  const parsed = parse(text, { ros2: true, skipTypeFixup: true });
  for (const definition of parsed) {
    for (const field of definition.definitions) {
      if (field.isComplex && !field.type.includes("/")) field.type = `${ownPackage}/${field.type}`;
    }
  }
  // Standard types our messages use come from ROS 2's definitions, not from our copies.
  return [...parsed, ...Object.values(distro)];
}

function definitionsFor(pkg, name, distro) {
  if (pkg === ownPackage) return ownDefinitions(name, distro);
  const root = distro[`${pkg}/${name}`];
  if (!root) return undefined;
  return [root, ...Object.values(distro).filter((d) => d !== root)];
}

function equal(expected, actual, path, failures) {
  if (Array.isArray(expected)) {
    const list = actual == null ? undefined : Array.from(actual);
    if (!list || list.length !== expected.length) {
      failures.push(`${path}: length ${list?.length} != ${expected.length}`);
      return;
    }
    expected.forEach((e, i) => equal(e, list[i], `${path}[${i}]`, failures));
  } else if (expected !== null && typeof expected === "object") {
    for (const [key, value] of Object.entries(expected)) {
      // ROS 2 builtin time/duration decode as {sec, nanosec}.
      equal(value, actual?.[key], `${path}.${key}`, failures);
    }
  } else if (typeof actual === "bigint") {
    if (String(actual) !== String(expected)) failures.push(`${path}: ${actual} != ${expected}`);
  } else if (actual !== expected) {
    failures.push(`${path}: ${JSON.stringify(actual)} != ${JSON.stringify(expected)}`);
  }
}

const stems = readdirSync(fixtureDir).filter((f) => f.endsWith(".cdr")).map((f) => f.slice(0, -4)).sort();
if (stems.length === 0) {
  console.error(`no fixtures in ${fixtureDir}`);
  process.exit(1);
}
let failed = 0;
let checked = 0;
for (const [distroName, distro] of [["humble", ros2humble], ["jazzy", ros2jazzy]]) {
  for (const stem of stems) {
    const [pkg, name] = stem.split("__");
    const definitions = definitionsFor(pkg, name, distro);
    if (!definitions) {
      if (pkg === "octomap_msgs") continue;  // not in rosmsg-msgs-common; checked with our .msg below
      console.error(`FAIL ${pkg}/msg/${name}: no ROS 2 ${distroName} definition`);
      failed++;
      continue;
    }
    const expected = JSON.parse(readFileSync(join(fixtureDir, `${stem}.json`), "utf8"));
    const bytes = readFileSync(join(fixtureDir, `${stem}.cdr`));
    const failures = [];
    try {
      const decoded = new MessageReader(definitions).readMessage(new Uint8Array(bytes));
      equal(expected, decoded, name, failures);
    } catch (e) {
      failures.push(`decode threw: ${e.message}`);
    }
    checked++;
    if (failures.length) {
      failed++;
      console.error(`FAIL ${pkg}/msg/${name} (${distroName}): ${failures.slice(0, 5).join("; ")}`);
    } else {
      console.log(`ok   ${pkg}/msg/${name} (${distroName}, ${bytes.length} bytes)`);
    }
  }
}
// octomap_msgs/Octomap is not in rosmsg-msgs-common: decode it with our .msg, whose text is
// octomap_msgs' upstream definition.
{
  const stem = "octomap_msgs__Octomap";
  const text = readFileSync(join(idlDir, "octomap_msgs", "msg", "Octomap.msg"), "utf8");
  const definitions = [...parse(text, { ros2: true, skipTypeFixup: true }), ...Object.values(ros2jazzy)];
  const expected = JSON.parse(readFileSync(join(fixtureDir, `${stem}.json`), "utf8"));
  const failures = [];
  try {
    equal(expected, new MessageReader(definitions).readMessage(new Uint8Array(readFileSync(join(fixtureDir, `${stem}.cdr`)))), "Octomap", failures);
  } catch (e) {
    failures.push(`decode threw: ${e.message}`);
  }
  checked++;
  if (failures.length) { failed++; console.error(`FAIL octomap_msgs/msg/Octomap: ${failures.join("; ")}`); }
  else console.log("ok   octomap_msgs/msg/Octomap (our .msg, upstream layout)");
}
console.log(`${checked - failed} of ${checked} decodes match`);
process.exit(failed ? 1 : 0);
