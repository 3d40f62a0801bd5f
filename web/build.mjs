// Bundles the decoder with esbuild: dist/mbmc.js (the library, ES module),
// dist/mbmc-decode.js (the node CLI), dist/testing.js (arithmetic by clause, for
// the tests) and dist/player.js (the page script with
// three.js, an IIFE that mbmc view inlines into its HTML). Type checking and the
// .d.ts files come from tsc (npm run build runs it first).
import { build } from "esbuild";
import { existsSync } from "node:fs";

const common = { bundle: true, sourcemap: false, legalComments: "none", logLevel: "warning" };

await build({ ...common, entryPoints: ["src/index.ts"], outfile: "dist/mbmc.js", format: "esm", platform: "neutral" });
await build({ ...common, entryPoints: ["src/cli/mbmc-decode.ts"], outfile: "dist/mbmc-decode.js", format: "esm",
              platform: "node", target: "node20" });
await build({ ...common, entryPoints: ["src/testing.ts"], outfile: "dist/testing.js", format: "esm", platform: "neutral" });
if (existsSync("src/player/main.ts")) {
  await build({ ...common, entryPoints: ["src/player/main.ts"], outfile: "dist/player.js", format: "iife",
                platform: "browser", target: "es2022", minify: true });
}
