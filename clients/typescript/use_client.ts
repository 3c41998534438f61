// What a design tool in TypeScript does with rjcalc: the types generated from
// openapi/openapi.json by openapi-typescript (default options), the openapi-fetch client, and the
// README's request bodies as they are written there (readme_bodies.ts).
// tests/service/test_generated_client.py generates the types, type-checks this file with tsc
// (strict) and runs it against a live server: `node build/use_client.js <base url>` prints one
// JSON line of what it saw (the same as use_sdk.ts).
import createClient from "openapi-fetch";
import type { components, paths } from "./generated/schema.js";
import { afcBody, bearingBody, invalidBearingBody, sweepBody } from "./readme_bodies.js";
import { fail, untilFinished } from "./shared.js";

type Schemas = components["schemas"];

const baseUrl = process.argv[2] ?? "http://127.0.0.1:8000";
const client = createClient<paths>({ baseUrl });

async function preset(name: string): Promise<Schemas["PresetResponse"]> {
  const { data, error } = await client.GET("/v1/presets/{name}", { params: { path: { name } } });
  return data ?? fail(`preset ${name}`, error);
}

async function bearing(): Promise<Record<string, unknown>> {
  const { data, error, response } = await client.POST("/v1/bearing", { body: bearingBody });
  if (!data) fail("bearing", error);
  const etag = response.headers.get("ETag") ?? fail("bearing ETag", null);
  // the declared If-None-Match header: the same request again is 304 Not Modified
  const again = await client.POST("/v1/bearing", {
    body: bearingBody,
    params: { header: { "If-None-Match": etag } },
  });
  return { eccentricity_ratio: data.eccentricity_ratio, not_modified: again.response.status };
}

async function afc(): Promise<Record<string, unknown>> {
  const body = afcBody(await preset("paper-interpreted"));
  const { data, error } = await client.POST("/v1/afc", {
    body,
    params: { header: { Accept: "application/json" } },
  });
  if (!data) fail("afc", error);
  const synchronous = data.branches.filter((branch) => branch.kind === "synchronous");
  return { method_used: data.method_used, synchronous: synchronous.length };
}

async function sweep(): Promise<Record<string, unknown>> {
  const body = sweepBody(await preset("jeffcott-flexible-damped-supports"));
  const posted = await client.POST("/v1/sweep", { body });
  const location = posted.response.headers.get("Location");
  // the declared link sweep -> sweep_job: its job_id is the body's id ($response.body#/id)
  const first = posted.data ?? fail("sweep", posted.error);
  const { job, polls } = await untilFinished(first, async (id) => {
    const polled = await client.GET("/v1/sweep/{job_id}", {
      params: { path: { job_id: id }, header: { Prefer: "wait=5" } },
    });
    return polled.data ?? fail("sweep poll", polled.error);
  });
  const points = job.result?.points.length ?? 0;
  return { status: job.status, points, polls, location, id: job.id };
}

async function errors(): Promise<Record<string, unknown>> {
  // declared error bodies: `error` is the service's ErrorBody, typed
  const missing = await client.GET("/v1/sweep/{job_id}", {
    params: { path: { job_id: "no-such-job" } },
  });
  const invalid = await client.POST("/v1/bearing", { body: invalidBearingBody() });
  const notFound: Schemas["ErrorBody"] | undefined = missing.error;
  const unprocessable: Schemas["ErrorBody"] | undefined = invalid.error;
  return {
    not_found: [missing.response.status, notFound?.detail[0]?.type],
    invalid: [invalid.response.status, unprocessable?.detail.map((item) => item.loc)],
  };
}

const seen = {
  bearing: await bearing(),
  afc: await afc(),
  sweep: await sweep(),
  errors: await errors(),
};
console.log(JSON.stringify(seen));
