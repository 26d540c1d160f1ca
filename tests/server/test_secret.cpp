// Secrets: made at random, compared in time that does not depend on where they differ, kept in
// files only their owner may read.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "net/secret.h"

using namespace iris::net;

TEST(Secrets, MadeAtRandomAndComparedWhole) {
    std::string a = make_secret(), b = make_secret();
    EXPECT_EQ(a.size(), 32u);
    EXPECT_NE(a, b);
    EXPECT_EQ(secret_problem(a), "");
    EXPECT_TRUE(same_secret(a, a));
    EXPECT_FALSE(same_secret(b, a));
    EXPECT_FALSE(same_secret(a.substr(0, 31), a));
    EXPECT_FALSE(same_secret(a + "0", a));
    EXPECT_FALSE(same_secret("", a));
    EXPECT_FALSE(same_secret("", ""));  // no secret set matches nothing
    EXPECT_NE(secret_problem(""), "");
    EXPECT_NE(secret_problem("with space"), "");
    EXPECT_NE(secret_problem("a&b"), "");
    EXPECT_NE(secret_problem(std::string(257, 'a')), "");
}

TEST(Secrets, FilesOnlyTheirOwnerMayRead) {
    std::filesystem::path dir = std::filesystem::temp_directory_path() / ("iris-secret-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    std::string file = (dir / "sim-token").string();
    std::string made = read_or_make_secret_file(file);
    struct stat st {};
    ASSERT_EQ(stat(file.c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0600u);
    EXPECT_EQ(read_or_make_secret_file(file), made);  // made once, read after
    EXPECT_EQ(read_secret_file(file), made);
    chmod(file.c_str(), 0644);
    try {
        read_secret_file(file);
        FAIL() << "a secret others may read was taken";
    } catch (const iris::Error& e) {
        EXPECT_NE(std::string(e.what()).find("chmod 600"), std::string::npos) << e.what();
    }
    std::string bad = (dir / "bad").string();
    std::ofstream(bad) << "two words\n";
    chmod(bad.c_str(), 0600);
    EXPECT_THROW(read_secret_file(bad), iris::Error);
    EXPECT_THROW(read_secret_file((dir / "missing").string()), iris::Error);
    std::filesystem::remove_all(dir);
}
