// The access checks of server/http/access.h on requests stated directly: which Host names and
// Origins are ours, which requests need the token and where it may be sent, and what each
// refusal says.

#include "server/http/access.h"

#include <gtest/gtest.h>

#include "server/serve_options.h"

namespace guk::http {
namespace {

AccessRequest Request(std::string_view method, std::string_view target) {
  AccessRequest r;
  r.method = method;
  r.target = target;
  r.host = "127.0.0.1:8080";
  r.content_type = "application/json";
  r.has_body = method == "POST";
  return r;
}

// CheckAccess's refusal (always a ready answer), or nullopt when the request may go on.
std::optional<api::Ready> Refused(const ServeOptions& options, const AccessRequest& request) {
  auto refusal = CheckAccess(options, request);
  if (!refusal) return std::nullopt;
  return std::get<api::Ready>(std::move(*refusal));
}

TEST(AccessTest, LoopbackAddressesLocalhostAndOurOwnNamesAreOurs) {
  ServeOptions options;
  options.host = "guk.internal";
  for (const char* host :
       {"127.0.0.1", "127.0.0.1:8080", "[::1]:8080", "::1", "localhost", "LocalHost:1",
        "a.localhost", "guk.internal:8080", "guk.internal.", "10.1.2.3:8080", "[fe80::1]"}) {
    EXPECT_TRUE(HostAllowed(options, host)) << host;
  }
  for (const char* host :
       {"evil.example", "localhost.evil.example", "guk.internal.evil", "127.0.0.1.nip.io", ""}) {
    EXPECT_FALSE(HostAllowed(options, host)) << host;
  }
}

TEST(AccessTest, AllowedHostsMatchExactlyOrByDomain) {
  ServeOptions options;
  options.allowed_hosts = {"lab.example.org", ".cluster.local"};
  EXPECT_TRUE(HostAllowed(options, "lab.example.org:8080"));
  EXPECT_TRUE(HostAllowed(options, "cluster.local"));
  EXPECT_TRUE(HostAllowed(options, "a.b.cluster.local"));
  EXPECT_FALSE(HostAllowed(options, "xlab.example.org"));
  EXPECT_FALSE(HostAllowed(options, "evilcluster.local"));
  options.allowed_hosts = {"*"};
  EXPECT_TRUE(HostAllowed(options, "anything.example"));
}

TEST(AccessTest, SameSecretComparesWholeStrings) {
  EXPECT_TRUE(SameSecret("abc", "abc"));
  EXPECT_FALSE(SameSecret("abd", "abc"));
  EXPECT_FALSE(SameSecret("ab", "abc"));
  EXPECT_FALSE(SameSecret("abcd", "abc"));
  EXPECT_FALSE(SameSecret("", "abc"));
  EXPECT_TRUE(SameSecret("", ""));
}

TEST(AccessTest, WithoutATokenOnlyHostOriginAndContentTypeAreChecked) {
  const ServeOptions options;
  EXPECT_FALSE(Refused(options, Request("POST", "/api/runs")));
  EXPECT_FALSE(Refused(options, Request("DELETE", "/api/runs/1")));
  AccessRequest form = Request("POST", "/api/runs");
  form.content_type = "multipart/form-data; boundary=x";
  const auto refused = Refused(options, form);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 415);
  EXPECT_NE(refused->body.find("multipart/form-data"), std::string::npos);
  AccessRequest empty = Request("POST", "/api/runs/1");
  empty.content_type = "";
  empty.has_body = false;
  EXPECT_FALSE(Refused(options, empty)) << "no body, nothing forged: the route answers";
  AccessRequest rebinding = Request("GET", "/api/runs");
  rebinding.host = "attacker.example";
  ASSERT_TRUE(Refused(options, rebinding));
  EXPECT_EQ(Refused(options, rebinding)->status, 421);
  EXPECT_NE(Refused(options, rebinding)->body.find("--allowed-hosts attacker.example"),
            std::string::npos);
}

TEST(AccessTest, ATokenGuardsChangesAndStreamsAndWithTokenReadsTheApiReads) {
  ServeOptions options;
  options.token = "t0ken";
  EXPECT_FALSE(Refused(options, Request("GET", "/api/runs")));
  EXPECT_EQ(Refused(options, Request("POST", "/api/runs"))->status, 401);
  AccessRequest stream = Request("GET", "/api/runs/1/stream?fps=10");
  stream.upgrade = true;
  EXPECT_EQ(Refused(options, stream)->status, 401);
  stream.target = "/api/runs/1/stream?fps=10&token=t0ken";
  EXPECT_FALSE(Refused(options, stream));
  AccessRequest post = Request("POST", "/api/runs");
  post.authorization = "Bearer t0ken";
  EXPECT_FALSE(Refused(options, post));
  post.authorization = "Basic t0ken";
  EXPECT_EQ(Refused(options, post)->status, 401);

  options.token_reads = true;
  EXPECT_EQ(Refused(options, Request("GET", "/api/runs"))->status, 401);
  EXPECT_FALSE(Refused(options, Request("GET", "/api/health")));
  EXPECT_FALSE(Refused(options, Request("GET", "/index.html"))) << "the page asks for it";
  EXPECT_FALSE(Refused(options, Request("GET", "/api/runs/1/samples?format=csv&token=t0ken")));
}

TEST(AccessTest, AForeignOriginMayReadButNotChangeOrStream) {
  const ServeOptions options;
  AccessRequest read = Request("GET", "/api/runs");
  read.origin = "http://evil.example";
  EXPECT_FALSE(Refused(options, read)) << "CORS keeps the answer from that page";
  AccessRequest post = Request("POST", "/api/runs");
  post.origin = "http://evil.example:8080";
  EXPECT_EQ(Refused(options, post)->status, 403);
  post.origin = "http://127.0.0.1:8080";
  EXPECT_FALSE(Refused(options, post));
  AccessRequest stream = Request("GET", "/api/runs/1/stream");
  stream.upgrade = true;
  stream.origin = "null";
  EXPECT_EQ(Refused(options, stream)->status, 403);
}

TEST(AccessTest, AnOriginIsWrittenTheWayABrowserSendsIt) {
  EXPECT_EQ(NormalOrigin("http://127.0.0.1:8080"), "http://127.0.0.1:8080");
  EXPECT_EQ(NormalOrigin("HTTP://LocalHost:80"), "http://localhost");
  EXPECT_EQ(NormalOrigin("https://guk.example:443"), "https://guk.example");
  EXPECT_EQ(NormalOrigin("https://guk.example:80"), "https://guk.example:80");
  EXPECT_EQ(NormalOrigin("http://[2001:DB8::1]:08080"), "http://[2001:db8::1]:8080");
  for (const char* not_one :
       {"null", "", "guk.example", "http://", "http://a/b", "http://a?x", "http://u@a",
        "http://a:99999", "http://a:", "http://a:b", "http://::1", "http://[]", "1http://a"}) {
    EXPECT_EQ(NormalOrigin(not_one), std::nullopt) << not_one;
  }
}

TEST(AccessTest, AnOriginIsOursWhenItIsTheHostOverHttpOrAllowed) {
  ServeOptions options;
  EXPECT_TRUE(OriginAllowed(options, "http://127.0.0.1:8080", "127.0.0.1:8080"));
  EXPECT_TRUE(OriginAllowed(options, "http://guk.lab", "GUK.lab:80"));
  EXPECT_TRUE(OriginAllowed(options, "http://[::1]:8080", "[::1]:8080"));
  // An address or a loopback name is not ours for that alone: the page came from elsewhere.
  for (const char* origin : {"http://203.0.113.5", "http://127.0.0.1:8081", "http://localhost:8080",
                             "https://127.0.0.1:8080", "http://[::1]:8080", "null"}) {
    EXPECT_FALSE(OriginAllowed(options, origin, "127.0.0.1:8080")) << origin;
  }
  EXPECT_FALSE(OriginAllowed(options, "http://127.0.0.1", "")) << "no Host, no own origin";
  options.allowed_origins = {"https://guk.lab.example"};
  EXPECT_TRUE(OriginAllowed(options, "https://guk.lab.example:443", "127.0.0.1:8080"));
  EXPECT_FALSE(OriginAllowed(options, "http://guk.lab.example", "127.0.0.1:8080"));
}

TEST(AccessTest, AllowedOriginsComeFromTheFlagOrTheVariable) {
  const auto environment = [](const std::string& name) -> std::optional<std::string> {
    if (name == "GUK_ALLOWED_ORIGINS") return "https://a.example,HTTP://B.example:80";
    return std::nullopt;
  };
  const auto from_variable = ParseServeArgs({}, environment);
  ASSERT_TRUE(from_variable);
  EXPECT_EQ(from_variable->allowed_origins,
            (std::vector<std::string>{"https://a.example", "http://b.example"}));
  const auto from_flag =
      ParseServeArgs({"--allowed-origins", "http://c.example:8080"}, environment);
  ASSERT_TRUE(from_flag);
  EXPECT_EQ(from_flag->allowed_origins, std::vector<std::string>{"http://c.example:8080"});
  testing::internal::CaptureStderr();
  const auto none = [](const std::string&) -> std::optional<std::string> { return std::nullopt; };
  EXPECT_FALSE(
      ParseServeArgs({"--allowed-origins", "https://a.example,https://b.example/app"}, none));
  EXPECT_NE(testing::internal::GetCapturedStderr().find(
                "error: --allowed-origins must be a comma-separated list of origins "
                "scheme://host[:port], http or https and no path "
                "(https://guk.example.org,http://10.0.0.5:8080); 'https://b.example/app' is not "
                "one"),
            std::string::npos);
}

TEST(AccessTest, TheTokenRidesInTheUrlOfAGetOnly) {
  ServeOptions options;
  options.token = "t0ken";
  options.token_reads = true;
  EXPECT_FALSE(Refused(options, Request("GET", "/api/runs/1/samples?format=csv&token=t0ken")));
  EXPECT_FALSE(Refused(options, Request("HEAD", "/api/runs/1/samples?token=t0ken")));
  EXPECT_FALSE(Refused(options, Request("GET", "/api/runs?tok%65n=t0ken")))
      << "a key is decoded like every query parameter";
  for (const char* method : {"POST", "PUT", "PATCH", "DELETE"}) {
    const auto refused = Refused(options, Request(method, "/api/runs/1?token=t0ken"));
    ASSERT_TRUE(refused) << method;
    EXPECT_EQ(refused->status, 401);
    EXPECT_NE(refused->body.find(std::string("a ") + method +
                                 " sends the token as Authorization: Bearer TOKEN"),
              std::string::npos)
        << refused->body;
  }
  AccessRequest both = Request("DELETE", "/api/runs/1?token=t0ken");
  both.authorization = "Bearer t0ken";
  EXPECT_FALSE(Refused(options, both)) << "the header decides";
}

}  // namespace
}  // namespace guk::http
