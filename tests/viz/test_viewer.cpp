// Tests of the viewer page builder (structure, decimation counts, embedded three.js) and the loopback
// HTTP server. The page's behaviour in a browser is tested by browser/viewer_test.mjs.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <thread>

#include "rpk/core/error.hpp"
#include "rpk/viz/http_server.hpp"
#include "rpk/viz/viewer.hpp"
#include "testing/scenes.hpp"

using namespace rpk;
using namespace rpk::viz;

TEST(Viewer, PageIsSelfContainedAndCountsDecimation) {
  PointCloud big = test::random_cloud(5000, 1.0f, 1);
  big.positions[10] = Vector3f::Constant(std::nanf(""));
  big.labels.assign(big.size(), 3);
  ViewerScene scene;
  scene.clouds = {{"big", &big}};
  scene.trajectories = {{"traj", {Vector3f(0, 0, 0), Vector3f(1, 0, 0)}}};
  ViewerSettings s;
  s.max_points_per_cloud = 1000;
  s.title = "A <test>";
  const auto page = build_viewer_page(scene, s);
  ASSERT_EQ(page.layers.size(), 2u);
  EXPECT_EQ(page.layers[0].shown, 1000u);
  EXPECT_EQ(page.layers[0].total, 4999u);
  EXPECT_EQ(page.layers[1].kind, "trajectory");
  EXPECT_NE(page.html.find("<title>A &lt;test&gt;</title>"), std::string::npos);
  EXPECT_NE(page.html.find("WebGLRenderer"), std::string::npos);  // three.js is inlined
  EXPECT_EQ(page.html.find("<script src"), std::string::npos);    // nothing loaded from elsewhere
  EXPECT_EQ(page.html.find("@DATA@"), std::string::npos);
  EXPECT_EQ(page.color_modes, (std::vector<std::string>{"label", "layer", "height"}));
  // Same input, same page (fixed-seed decimation).
  EXPECT_EQ(build_viewer_page(scene, s).html, page.html);
}

TEST(Viewer, EmptySceneAndBadBoxesThrow) {
  EXPECT_THROW(build_viewer_page({}), InvalidArgument);
  const auto boxes = parse_viewer_boxes_json(R"({"boxes": [{"center": [1, 2, 3], "size": [1, 1, 2], "yaw": 0.5, "label": "car"}]})");
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_DOUBLE_EQ(boxes[0].yaw, 0.5);
  EXPECT_EQ(boxes[0].label, "car");
  EXPECT_THROW(parse_viewer_boxes_json(R"([{"center": [1, 2]}])", "b.json"), ParseError);
  EXPECT_THROW(parse_viewer_boxes_json(R"([{"center": [1, 2, 3], "size": [0, 1, 1]}])", "b.json"), ParseError);
  EXPECT_THROW(parse_viewer_boxes_json("nope", "b.json"), ParseError);
}

TEST(Viewer, LoopbackServerAnswersGetAndNotFound) {
  LoopbackHttpServer server(0);
  ASSERT_GT(server.port(), 0);
  std::thread t([&] { server.serve("<html>hello</html>", 2); });
  auto get = [&](const std::string& target) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(std::uint16_t(server.port()));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    const std::string req = "GET " + target + " HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n";
    EXPECT_EQ(::send(fd, req.data(), req.size(), 0), ssize_t(req.size()));
    std::string reply;
    char buf[1024];
    for (ssize_t n; (n = ::recv(fd, buf, sizeof buf, 0)) > 0;) reply.append(buf, std::size_t(n));
    ::close(fd);
    return reply;
  };
  const std::string ok = get("/");
  const std::string missing = get("/secret");
  t.join();
  EXPECT_EQ(ok.rfind("HTTP/1.0 200 OK", 0), 0u);
  EXPECT_NE(ok.find("Content-Length: 18"), std::string::npos);
  EXPECT_NE(ok.find("<html>hello</html>"), std::string::npos);
  EXPECT_EQ(missing.rfind("HTTP/1.0 404", 0), 0u);
  EXPECT_THROW(LoopbackHttpServer(70000), InvalidArgument);
}
