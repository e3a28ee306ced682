// The MMCA extension: starts `mmca lsp` (stdio) for .mmca files. The grammar and the language
// configuration need no code; this file only connects the language server.
"use strict";
const vscode = require("vscode");
const { LanguageClient, TransportKind } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const config = vscode.workspace.getConfiguration("mmca");
  const command = config.get("server.path", "mmca");
  const args = ["lsp"];
  for (const dir of config.get("server.libraryPath", [])) args.push("--lib", dir);
  const server = { command, args, transport: TransportKind.stdio };
  client = new LanguageClient("mmca", "MMCA language server", { run: server, debug: server }, {
    documentSelector: [{ scheme: "file", language: "mmca" }],
  });
  client.start();
  context.subscriptions.push({ dispose: () => client && client.stop() });
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
