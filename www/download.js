// @ts-check
// Saving a text as a file the browser downloads.

/** Offers `text` as the file `name` (MIME `type`). */
export function download(name, text, type) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(new Blob([text], { type }));
  a.download = name;
  a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}
