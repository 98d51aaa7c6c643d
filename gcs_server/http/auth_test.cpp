#include "gcs_server/http/auth.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <thread>
#include <vector>

#include "shared/testing/test_data.h"

namespace cartomatic::gcs {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr char kToken[] = "00112233445566778899aabbccddeeff";

unsigned ModeOf(const fs::path& path) {
  struct stat st {};
  EXPECT_EQ(::stat(path.c_str(), &st), 0);
  return st.st_mode & 0777;
}

TEST(TokenFileTest, CreatedOnceWithMode0600ThenReused) {
  const fs::path dir = fs::path(cartomatic::testing::TempDir()) / "data";
  auto first = LoadOrCreateToken(dir);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  EXPECT_TRUE(first->created);
  EXPECT_EQ(first->token.size(), 32u);
  EXPECT_EQ(first->token.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_EQ(ModeOf(dir / "token"), 0600u);

  auto second = LoadOrCreateToken(dir);
  ASSERT_TRUE(second.ok()) << second.status().ToString();
  EXPECT_FALSE(second->created);
  EXPECT_EQ(second->token, first->token);
  // No temporary files are left behind.
  size_t entries = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1u);
}

TEST(TokenFileTest, ConcurrentStartsAgreeOnOneToken) {
  const fs::path dir = fs::path(cartomatic::testing::TempDir()) / "data";
  std::vector<std::string> tokens(8);
  std::vector<int> created(8, 0);
  std::vector<std::thread> threads;
  for (int i = 0; i < 8; ++i) {
    threads.emplace_back([&, i] {
      auto token = LoadOrCreateToken(dir);
      if (token.ok()) {
        tokens[i] = token->token;
        created[i] = token->created;
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(std::set<std::string>(tokens.begin(), tokens.end()).size(), 1u);
  EXPECT_FALSE(tokens[0].empty());
  int creators = 0;
  for (int c : created) creators += c;
  EXPECT_EQ(creators, 1);
}

TEST(TokenFileTest, RefusesATokenReadableByOthers) {
  const fs::path dir = fs::path(cartomatic::testing::TempDir()) / "data";
  ASSERT_TRUE(LoadOrCreateToken(dir).ok());
  fs::permissions(dir / "token", fs::perms(0644));
  auto loaded = LoadOrCreateToken(dir);
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(loaded.status().message(), HasSubstr("0644"));
  EXPECT_THAT(loaded.status().message(), HasSubstr("chmod 600"));
  EXPECT_THAT(loaded.status().message(), HasSubstr((dir / "token").string()));
}

TEST(TokenFileTest, RejectsAMalformedToken) {
  const fs::path dir = fs::path(cartomatic::testing::TempDir()) / "data";
  fs::create_directories(dir);
  std::ofstream(dir / "token") << "not a token\n";
  fs::permissions(dir / "token", fs::perms(0600));
  auto loaded = LoadOrCreateToken(dir);
  ASSERT_FALSE(loaded.ok());
  EXPECT_EQ(loaded.status().code(), StatusCode::kDataLoss);
}

TEST(AuthTest, ConstantTimeEquals) {
  EXPECT_TRUE(ConstantTimeEquals("abc", "abc"));
  EXPECT_FALSE(ConstantTimeEquals("abc", "abd"));
  EXPECT_FALSE(ConstantTimeEquals("abc", "abcd"));
  EXPECT_FALSE(ConstantTimeEquals("", "a"));
  EXPECT_TRUE(ConstantTimeEquals("", ""));
}

TEST(AuthTest, LoginLogoutAndWho) {
  Authenticator auth(kToken);
  EXPECT_FALSE(auth.Login("wrong"));
  EXPECT_FALSE(auth.Login(""));
  auto a = auth.Login(kToken);
  auto b = auth.Login(kToken);
  ASSERT_TRUE(a && b);
  EXPECT_NE(*a, *b);
  EXPECT_EQ(auth.SessionWho(*a), "session 1");
  EXPECT_EQ(auth.SessionWho(*b), "session 2");
  auth.Logout(*a);
  EXPECT_FALSE(auth.SessionWho(*a));
  EXPECT_EQ(auth.SessionWho(*b), "session 2");
  auth.Logout("unknown");  // Harmless.
  EXPECT_EQ(auth.session_count(), 1u);
}

TEST(AuthTest, SessionTableIsBoundedOldestFirst) {
  Authenticator auth(kToken, AuthOptions{.max_sessions = 3, .throttle = {}});
  std::vector<std::string> ids;
  for (int i = 0; i < 5; ++i) ids.push_back(*auth.Login(kToken));
  EXPECT_EQ(auth.session_count(), 3u);
  EXPECT_FALSE(auth.SessionWho(ids[0]));
  EXPECT_FALSE(auth.SessionWho(ids[1]));
  EXPECT_EQ(auth.SessionWho(ids[4]), "session 5");
}

TEST(AuthTest, AuthenticateFromHeaders) {
  Authenticator auth(kToken);
  const std::string id = *auth.Login(kToken);
  EXPECT_EQ(auth.Authenticate("a=1; cartomatic_session=" + id + "; b=2", ""), "session 1");
  EXPECT_EQ(auth.Authenticate("", std::string("Bearer ") + kToken), "bearer");
  EXPECT_EQ(auth.Authenticate("", std::string("BEARER  ") + kToken + " "), "bearer");
  EXPECT_FALSE(auth.Authenticate("", "Bearer x"));
  EXPECT_FALSE(auth.Authenticate("", std::string("Basic ") + kToken));
  EXPECT_FALSE(auth.Authenticate("cartomatic_session=forged", ""));
  EXPECT_FALSE(auth.Authenticate("xcartomatic_session=" + id, ""));
  // A stale cookie does not hide a valid bearer token.
  EXPECT_EQ(auth.Authenticate("cartomatic_session=stale", std::string("Bearer ") + kToken),
            "bearer");
}

TEST(AuthTest, ConcurrentLoginsAreSafe) {
  Authenticator auth(kToken, AuthOptions{.max_sessions = 50, .throttle = {}});
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < 500; ++i) {
        auto id = auth.Login(kToken);
        if (id && i % 2) auth.Logout(*id);
        (void)auth.Authenticate("cartomatic_session=" + id.value_or(""), "");
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_LE(auth.session_count(), 50u);
}

TEST(AuthTest, CookieHelpers) {
  EXPECT_EQ(FindCookie("a=1; b = 2 ;c=\"3\"", "b"), "2");
  EXPECT_EQ(FindCookie("a=1; b = 2 ;c=\"3\"", "c"), "3");
  EXPECT_FALSE(FindCookie("a=1", "b"));
  EXPECT_FALSE(FindCookie("", "a"));
  EXPECT_EQ(SessionCookie("xyz"), "cartomatic_session=xyz; HttpOnly; SameSite=Strict; Path=/");
}

}  // namespace
}  // namespace cartomatic::gcs
