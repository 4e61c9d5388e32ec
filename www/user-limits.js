// @ts-check
// The limits of "your controller", one place for the page (user-controller.js) and the
// worker that runs the code (user-worker.js).

/** The longest a call of the user's code may take (ms). */
export const CALL_LIMIT_MS = 20;
/** Calls in a row over the limit that stop the lane (a lone late call is the machine's). */
export const LATE_CALLS = 3;
