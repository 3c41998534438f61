// The same calls as use_client.ts through the SDK that @hey-api/openapi-ts generates from
// openapi/openapi.json (default options; its fetch client), with the README's bodies of
// readme_bodies.ts: `node build/use_sdk.js <base url>` prints the same JSON line.
import { client } from "./generated/sdk/client.gen.js";
import type { PresetResponse } from "./generated/sdk/index.js";
import { afc, bearing, preset, sweep, sweepJob } from "./generated/sdk/sdk.gen.js";
import { afcBody, bearingBody, invalidBearingBody, sweepBody } from "./readme_bodies.js";
import { fail, untilFinished } from "./shared.js";

client.setConfig({ baseUrl: process.argv[2] ?? "http://127.0.0.1:8000" });

async function named(name: string): Promise<PresetResponse> {
  const { data, error } = await preset({ path: { name } });
  return data ?? fail(`preset ${name}`, error);
}

async function point(): Promise<Record<string, unknown>> {
  const { data, error, response } = await bearing({ body: bearingBody });
  if (!data) fail("bearing", error);
  const etag = response.headers.get("ETag") ?? fail("bearing ETag", null);
  const again = await bearing({ body: bearingBody, headers: { "If-None-Match": etag } });
  return { eccentricity_ratio: data.eccentricity_ratio, not_modified: again.response.status };
}

async function characteristic(): Promise<Record<string, unknown>> {
  const body = afcBody(await named("paper-interpreted"));
  const { data, error } = await afc({ body, headers: { Accept: "application/json" } });
  if (!data) fail("afc", error);
  const synchronous = data.branches.filter((branch) => branch.kind === "synchronous");
  return { method_used: data.method_used, synchronous: synchronous.length };
}

async function study(): Promise<Record<string, unknown>> {
  const body = sweepBody(await named("jeffcott-flexible-damped-supports"));
  const posted = await sweep({ body });
  const location = posted.response.headers.get("Location");
  // the declared link sweep -> sweep_job: its job_id is the body's id ($response.body#/id)
  const first = posted.data ?? fail("sweep", posted.error);
  const { job, polls } = await untilFinished(first, async (id) => {
    const polled = await sweepJob({ path: { job_id: id }, headers: { Prefer: "wait=5" } });
    return polled.data ?? fail("sweep poll", polled.error);
  });
  const points = job.result?.points.length ?? 0;
  return { status: job.status, points, polls, location, id: job.id };
}

async function errors(): Promise<Record<string, unknown>> {
  const missing = await sweepJob({ path: { job_id: "no-such-job" } });
  const invalid = await bearing({ body: invalidBearingBody() });
  return {
    not_found: [missing.response.status, missing.error?.detail[0]?.type],
    invalid: [invalid.response.status, invalid.error?.detail.map((item) => item.loc)],
  };
}

const seen = {
  bearing: await point(),
  afc: await characteristic(),
  sweep: await study(),
  errors: await errors(),
};
console.log(JSON.stringify(seen));
