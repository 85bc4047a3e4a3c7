#!/usr/bin/env python3
"""Checks README.md and docs/*.md against the code they describe.

- Every line of a fenced shell block (sh, bash, shell, console; `$ ` lines of an untagged
  block) that invokes `guk` (or a path ending in /guk) names a subcommand of `guk --help`, and
  every `--flag` it passes appears in that subcommand's help.
- Every `curl` line names a route (method + path, ids replaced) that is an operation of
  server/api/openapi/openapi.json.
- Every relative link resolves to a file of the repository, and its #anchor to a heading of it.
- The README's walkthrough runs end to end: its shell blocks, in order, in a fresh folder,
  with the REST steps against a `guk serve` of its own; then the files it writes are checked.

Usage: doc_check.py SOURCE_DIR GUK
A failure names the document and the line.
"""

import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile

SHELL_TAGS = {"sh", "bash", "shell", "console"}
SAMPLES_HEADER = ("t,robot,x,y,theta,vx,vy,omega,ex,ey,etheta,e_norm,uce_r,uce_l,uci_r,uci_l,"
                  "region_active")
WALKTHROUGH = "## A 10-minute walkthrough"
PORT_IN_DOCS = "http://127.0.0.1:8080"


class Failures:
    def __init__(self):
        self.messages = []

    def add(self, doc, line, message):
        self.messages.append(f"{doc}:{line}: {message}")


def documents(source):
    names = ["README.md"] + sorted(
        os.path.join("docs", n) for n in os.listdir(os.path.join(source, "docs"))
        if n.endswith(".md"))
    return [(n, open(os.path.join(source, n), encoding="utf-8").read()) for n in names]


def fenced_blocks(text):
    """Yields (tag, [(line number, text)]) for each fenced block."""
    tag, lines = None, []
    for number, line in enumerate(text.split("\n"), 1):
        stripped = line.strip()
        if tag is None and stripped.startswith("```"):
            tag, lines = stripped[3:].strip(), []
        elif tag is not None and stripped.startswith("```"):
            yield tag, lines
            tag = None
        elif tag is not None:
            lines.append((number, line))


def command_lines(tag, lines):
    """The shell command lines of a block: heredoc bodies left out, continuations joined."""
    result, heredoc_end, pending, pending_number = [], None, "", 0
    for number, line in lines:
        if heredoc_end is not None:
            if line.strip() == heredoc_end:
                heredoc_end = None
            continue
        if tag not in SHELL_TAGS:
            if not line.startswith("$ "):
                continue
            line = line[2:]
        if not pending:
            pending_number = number
        if line.rstrip().endswith("\\"):
            pending += line.rstrip()[:-1] + " "
            continue
        pending += line
        heredoc = re.search(r"<<-?\s*'?\"?(\w+)'?\"?", pending)
        if heredoc:
            heredoc_end = heredoc.group(1)
        result.append((pending_number, pending))
        pending = ""
    return result


def tokens(command):
    lexer = shlex.shlex(command, posix=True, punctuation_chars=True)
    lexer.whitespace_split = True
    lexer.commenters = "#"
    try:
        return list(lexer)
    except ValueError:
        return command.split()


def segments(words):
    """Splits a command's words at |, &&, ||, ;, ( and ), and drops redirections."""
    segment = []
    for word in words:
        if word and set(word) <= set("|&;()<>"):
            if segment:
                yield segment
            segment = []
        else:
            segment.append(word)
    if segment:
        yield segment


class GukHelp:
    def __init__(self, guk):
        self.guk = guk
        self.top = self.run("--help")
        self.subcommands = set(re.findall(r"^\s*guk (\w+)", self.top, re.M))
        self.cache = {}

    def run(self, *arguments):
        done = subprocess.run([self.guk, *arguments], capture_output=True, text=True, timeout=60)
        return done.stdout + done.stderr

    def help(self, words):
        """The help text of the subcommand that words (after guk) name."""
        key = tuple(words)
        if key not in self.cache:
            lines = [l for l in self.top.split("\n") if re.match(rf"\s*guk {' '.join(words)}\b", l)]
            self.cache[key] = "\n".join(lines) + "\n" + self.run(*words, "--help")
        return self.cache[key]


def check_guk(doc, number, segment, guk_help, failures):
    for i, word in enumerate(segment):
        if "=" in word or os.path.basename(word) != "guk" or i + 1 == len(segment):
            continue
        arguments = segment[i + 1:]
        first = arguments[0]
        if first.startswith("--"):
            names, flags_from = [], arguments
            help_text = guk_help.top
        elif re.fullmatch(r"[a-z]+", first):
            if first not in guk_help.subcommands:
                failures.add(doc, number, f"`guk {first}` is not a subcommand of `guk --help` "
                             f"({', '.join(sorted(guk_help.subcommands))})")
                return
            names = [first]
            if first == "sweep" and len(arguments) > 1 and re.fullmatch(r"[a-z]+", arguments[1]):
                names.append(arguments[1])
            flags_from = arguments[len(names):]
            help_text = guk_help.help(names)
        else:
            continue  # guk as an argument (a script's binary, an image name with a path)
        for flag in flags_from:
            if not flag.startswith("--"):
                continue
            flag = flag.split("=", 1)[0].rstrip("]")
            if not re.search(rf"(?<![\w-]){re.escape(flag)}(?![\w-])", help_text):
                failures.add(doc, number, f"`guk {' '.join(names)}` has no option {flag} "
                             f"(not in its --help)")
        return


def openapi_operations(source):
    document = json.load(open(os.path.join(source, "server/api/openapi/openapi.json")))
    operations = []
    for path, item in document["paths"].items():
        pattern = "^" + re.sub(r"\\\{[^/]+?\\\}", "[^/]+", re.escape(path)) + "$"
        methods = {m.upper() for m in item if m in
                   ("get", "put", "post", "delete", "patch", "head", "options")}
        if "GET" in methods:
            methods.add("HEAD")
        operations.append((re.compile(pattern), methods, path))
    return operations


def check_curl(doc, number, segment, operations, failures):
    if "curl" not in segment:
        return
    arguments = segment[segment.index("curl") + 1:]
    method, url = None, None
    body_flags = {"--json", "-d", "--data", "--data-binary", "--data-raw", "-F", "--form"}
    for i, argument in enumerate(arguments):
        if argument in ("-X", "--request") and i + 1 < len(arguments):
            method = arguments[i + 1].upper()
        elif argument in body_flags and method is None:
            method = "POST"
        elif argument in ("-I", "--head") and method is None:
            method = "HEAD"
        elif "/api/" in argument and url is None:
            url = argument
    if url is None:
        failures.add(doc, number, "a curl line without an /api/ route")
        return
    method = method or "GET"
    path = re.sub(r"^.*?(/api/)", r"\1", url).split("?", 1)[0].split("#", 1)[0]
    for pattern, methods, _ in operations:
        if pattern.match(path) and method in methods:
            return
    failures.add(doc, number, f"{method} {path} is not an operation of "
                 "server/api/openapi/openapi.json")


def slug(heading):
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def anchors(text):
    result, in_block = set(), False
    for line in text.split("\n"):
        if line.strip().startswith("```"):
            in_block = not in_block
        elif not in_block and line.startswith("#"):
            result.add(slug(line.lstrip("#")))
    return result


def check_links(source, doc, text, failures):
    in_block = False
    for number, line in enumerate(text.split("\n"), 1):
        if line.strip().startswith("```"):
            in_block = not in_block
            continue
        if in_block:
            continue
        for target in re.findall(r"\]\(([^)\s]+)\)", re.sub(r"`[^`]*`", "", line)):
            if re.match(r"^[a-z]+:", target):
                continue
            file_part, _, anchor = target.partition("#")
            path = (os.path.join(source, doc) if not file_part else
                    os.path.normpath(os.path.join(source, os.path.dirname(doc), file_part)))
            if not os.path.exists(path):
                failures.add(doc, number, f"the link {target} names no file of the repository")
            elif anchor and path.endswith(".md"):
                if anchor not in anchors(open(path, encoding="utf-8").read()):
                    failures.add(doc, number, f"the link {target}: no heading #{anchor} in "
                                 f"{os.path.relpath(path, source)}")


def walkthrough_script(readme):
    start = readme.index(WALKTHROUGH)
    end = readme.find("\n## ", start + len(WALKTHROUGH))
    section = readme[start:end]
    script = []
    for tag, lines in fenced_blocks(section):
        if tag in SHELL_TAGS:
            script.extend(text for _, text in lines)
    return "\n".join(script) + "\n"


def run_walkthrough(source, guk, readme, failures):
    if WALKTHROUGH not in readme:
        failures.add("README.md", 1, f"no section '{WALKTHROUGH}' to run")
        return
    script = walkthrough_script(readme)
    work = tempfile.mkdtemp(prefix="guk-walkthrough-")
    server = None
    try:
        bin_dir = os.path.join(work, "bin")
        os.mkdir(bin_dir)
        os.symlink(os.path.abspath(guk), os.path.join(bin_dir, "guk"))
        env = dict(os.environ, PATH=bin_dir + os.pathsep + os.environ.get("PATH", ""))
        if PORT_IN_DOCS in script:
            if shutil.which("curl") is None:
                print("doc_check: curl is not installed; the walkthrough's REST steps are left out")
                script = re.sub(r"(?m)^.*(curl|\$RUN|^U=|^sleep).*$", "", script)
            else:
                server = subprocess.Popen(
                    [guk, "serve", "--port", "0", "--db", os.path.join(work, "guk.db"),
                     "--web", os.path.join(source, "web")],
                    stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
                line = server.stdout.readline()
                match = re.search(r"listening on (http://[\d.:]+)", line)
                if not match:
                    failures.add("README.md", 0, f"walkthrough: guk serve printed {line!r}")
                    return
                script = script.replace(PORT_IN_DOCS, match.group(1))
        done = subprocess.run(["bash", "-euo", "pipefail", "-c", script], cwd=work, env=env,
                              capture_output=True, text=True, timeout=600)
        line = readme[:readme.index(WALKTHROUGH)].count("\n") + 1
        if done.returncode != 0:
            failures.add("README.md", line, f"the walkthrough's commands exit {done.returncode}:"
                         f"\n{done.stdout[-2000:]}\n{done.stderr[-2000:]}")
            return
        folder = os.path.join(work, "out", "walkthrough")
        samples = os.path.join(folder, "out/mine/samples.csv")
        header = open(samples).readline().strip() if os.path.exists(samples) else None
        if header != SAMPLES_HEADER:
            failures.add("README.md", line, f"walkthrough: samples.csv header is {header!r}")
        summary = json.load(open(os.path.join(folder, "out/mine/summary.json")))
        if summary["status"] != "completed" or summary["frames"] != 601:
            failures.add("README.md", line, f"walkthrough: the run ended {summary['status']} "
                         f"with {summary['frames']} frames")
        rows = open(os.path.join(folder, "out/sweep/summary.csv")).read().strip().split("\n")
        if len(rows) != 7 or not rows[0].startswith("point,alpha,beta,"):
            failures.add("README.md", line, f"walkthrough: the sweep's summary.csv is {rows[:2]}")
        if "t = 60.0 final" not in done.stdout:
            failures.add("README.md", line, "walkthrough: analyse.py did not print the final "
                         f"errors at t = 60.0:\n{done.stdout[-1000:]}")
        if server is not None and '"params":{"alpha":8}' not in done.stdout:
            failures.add("README.md", line, "walkthrough: the live run's events have no set of "
                         f"alpha 8:\n{done.stdout[-1000:]}")
    finally:
        if server is not None:
            server.terminate()
            server.wait(timeout=30)
        shutil.rmtree(work, ignore_errors=True)


def main():
    source, guk = sys.argv[1], sys.argv[2]
    failures = Failures()
    guk_help = GukHelp(guk)
    operations = openapi_operations(source)
    checked = {"guk": 0, "curl": 0}
    for doc, text in documents(source):
        check_links(source, doc, text, failures)
        for tag, lines in fenced_blocks(text):
            for number, command in command_lines(tag, lines):
                for segment in segments(tokens(command)):
                    if any(os.path.basename(w) == "guk" and "=" not in w for w in segment):
                        checked["guk"] += 1
                    checked["curl"] += "curl" in segment
                    check_guk(doc, number, segment, guk_help, failures)
                    check_curl(doc, number, segment, operations, failures)
    readme = open(os.path.join(source, "README.md"), encoding="utf-8").read()
    run_walkthrough(source, guk, readme, failures)
    for message in failures.messages:
        print(message)
    print(f"doc_check: {checked['guk']} guk and {checked['curl']} curl commands checked, "
          f"{len(failures.messages)} problems")
    return 1 if failures.messages else 0


if __name__ == "__main__":
    sys.exit(main())
