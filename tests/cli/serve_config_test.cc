// `guk serve` configuration as an operator meets it: flags and GUK_* environment variables
// (flags win), --help listing every option with its variable and default, --check-config, and a
// bad value named by the flag or the variable that carried it.

#include <sys/wait.h>

#include <cctype>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace {

struct Output {
  int exit_code = -1;
  std::string text;  // stdout and stderr
};

// Runs `env ENV guk serve ARGS` with a clean GUK_* environment.
Output Serve(const std::string& env, const std::string& args) {
  const std::string command = "env -u GUK_TOKEN -u GUK_PORT -u GUK_HOST " + env +
                              " '" GUK_BINARY "' serve " + args + " 2>&1";
  Output out;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) out.text += buffer;
  const int status = pclose(pipe);
  out.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

bool Has(const Output& out, const std::string& text) {
  return out.text.find(text) != std::string::npos;
}

TEST(ServeConfigTest, HelpListsEveryOptionWithItsVariableAndDefault) {
  const Output help = Serve("", "--help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* line : {"--host ADDRESS",
                           "GUK_HOST, default 127.0.0.1",
                           "--port PORT",
                           "GUK_PORT, default 8080",
                           "GUK_DB, default ./data/guk.db",
                           "GUK_WEB, default ./web",
                           "GUK_WORKERS, default one per core",
                           "GUK_TOKEN, default none",
                           "GUK_TOKEN_READS, default false",
                           "GUK_ALLOWED_HOSTS",
                           "GUK_MAX_BODY, default 16777216",
                           "GUK_MAX_HEADER, default 8192",
                           "GUK_MAX_QUEUED, default 64",
                           "GUK_MAX_ROBOTS, default 100000",
                           "GUK_MAX_ROBOT_FRAMES, default 5e+07",
                           "GUK_MAX_EXPRESSION, default 4096",
                           "GUK_MAX_WS_MESSAGE, default 65536",
                           "GUK_REQUEST_TIMEOUT, default 15",
                           "GUK_IDLE_TIMEOUT, default 60",
                           "GUK_LOG_FORMAT, default text",
                           "GUK_RETAIN_RUNS, default 0",
                           "GUK_RETAIN_DAYS, default 0"}) {
    EXPECT_TRUE(Has(help, line)) << line << "\n" << help.text;
  }
}

TEST(ServeConfigTest, VariablesSetOptionsAndFlagsWinOverThem) {
  const Output out = Serve(
      "GUK_PORT=9999 GUK_WORKERS=3 GUK_MAX_BODY=1000 GUK_TOKEN=abc "
      "GUK_TOKEN_READS=true GUK_ALLOWED_HOSTS=a.example,b.example "
      "GUK_LOG_FORMAT=json GUK_RETAIN_DAYS=7.5",
      "--check-config --port 7000 --max-body=2000");
  EXPECT_EQ(out.exit_code, 0) << out.text;
  for (const char* line :
       {"GUK_PORT=7000\n", "GUK_WORKERS=3\n", "GUK_MAX_BODY=2000\n", "GUK_TOKEN=(set)\n",
        "GUK_TOKEN_READS=true\n", "GUK_ALLOWED_HOSTS=a.example,b.example\n",
        "GUK_LOG_FORMAT=json\n", "GUK_RETAIN_DAYS=7.5\n", "GUK_HOST=127.0.0.1\n"}) {
    EXPECT_TRUE(Has(out, line)) << line << "\n" << out.text;
  }
  EXPECT_FALSE(Has(out, "abc")) << "the token is not printed";
}

TEST(ServeConfigTest, ABadValueInAVariableNamesTheVariable) {
  const Output port = Serve("GUK_PORT=http", "--check-config");
  EXPECT_EQ(port.exit_code, 2);
  EXPECT_TRUE(Has(port,
                  "error: environment variable GUK_PORT must be a port in [0, 65535], got "
                  "'http'"))
      << port.text;
  const Output workers = Serve("GUK_WORKERS=0", "--check-config");
  EXPECT_EQ(workers.exit_code, 2);
  EXPECT_TRUE(Has(workers, "GUK_WORKERS must be a number of threads in [1, 256], got '0'"))
      << workers.text;
  const Output reads = Serve("GUK_TOKEN_READS=maybe", "--check-config");
  EXPECT_TRUE(Has(reads, "GUK_TOKEN_READS must be true or false")) << reads.text;
  const Output format = Serve("GUK_LOG_FORMAT=xml", "--check-config");
  EXPECT_TRUE(Has(format, "GUK_LOG_FORMAT must be text or json, got 'xml'")) << format.text;
}

TEST(ServeConfigTest, ABadFlagIsNamedToo) {
  const Output flag = Serve("", "--check-config --max-body -5");
  EXPECT_EQ(flag.exit_code, 2);
  EXPECT_TRUE(Has(flag, "error: --max-body must be a positive integer, got '-5'")) << flag.text;
  const Output unknown = Serve("", "--check-config --colour blue");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_TRUE(Has(unknown, "error: unknown option '--colour'")) << unknown.text;
  const Output missing = Serve("", "--check-config --port");
  EXPECT_TRUE(Has(missing, "error: --port needs a value (PORT)")) << missing.text;
}

TEST(ServeConfigTest, AnEmptyValueAfterTheEqualsSignSetsTheOptionEmpty) {
  const Output out = Serve("GUK_TOKEN=abc", "--check-config --token= --port 7000");
  EXPECT_EQ(out.exit_code, 0) << out.text;
  EXPECT_TRUE(Has(out, "GUK_TOKEN=\n")) << out.text;
  EXPECT_TRUE(Has(out, "GUK_PORT=7000\n")) << out.text;
}

TEST(ServeConfigTest, TheReadmeTableHasARowForEveryOptionOfHelp) {
  std::ifstream file(GUK_SOURCE_DIR "/README.md");
  std::stringstream readme;
  readme << file.rdbuf();
  const std::string text = readme.str();
  const std::size_t start = text.find("### Configuration");
  ASSERT_NE(start, std::string::npos);
  const std::string section = text.substr(start, text.find("\n### ", start + 1) - start);
  std::vector<std::string> rows;
  std::istringstream lines(section);
  for (std::string line; std::getline(lines, line);) {
    if (line.starts_with("| `--")) rows.push_back(line);
  }
  const Output help = Serve("", "--help");
  const std::regex option(R"(\n  --([a-z-]+))");
  int options = 0;
  for (auto it = std::sregex_iterator(help.text.begin(), help.text.end(), option);
       it != std::sregex_iterator(); ++it, ++options) {
    const std::string name = (*it)[1];
    std::string variable = "GUK_" + name;
    for (char& c : variable) c = c == '-' ? '_' : static_cast<char>(std::toupper(c));
    bool found = false;
    for (const std::string& row : rows) {
      found = found || (row.find("`--" + name + "`") != std::string::npos &&
                        row.find("`" + variable + "`") != std::string::npos);
    }
    EXPECT_TRUE(found) << "README's configuration table has no row for --" << name << " and "
                       << variable;
  }
  EXPECT_GT(options, 30) << help.text;
}

}  // namespace
