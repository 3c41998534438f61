// What use_client.ts and use_sdk.ts share besides the README's bodies: failing loudly, and
// polling a job (as either client types it) until it has finished.

export function fail(what: string, answer: unknown): never {
  throw new Error(`${what}: ${JSON.stringify(answer)}`);
}

/** Follow the link from a job's POST answer to its GET (by the id the link names) at least
 * once, and poll until the job has finished (an identical request may be given a job that has
 * finished already); the finished job and the number of polls. */
export async function untilFinished<J extends { id: string; status: string }>(
  posted: J,
  get: (id: string) => Promise<J>,
): Promise<{ job: J; polls: number }> {
  let job = posted;
  let polls = 0;
  do {
    job = await get(posted.id);
    polls += 1;
  } while (["queued", "running"].includes(job.status));
  return { job, polls };
}
