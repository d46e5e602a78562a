// Tests src/render/gl_handle.h: the handle's ownership rules with a counting delete function
// (no GL needed), then each kind of handle deleting its kind of object on a real context.

#include "render/gl_handle.h"

#include <gtest/gtest.h>

#include <type_traits>
#include <utility>
#include <vector>

#include "render/egl_context.h"

namespace floc {
namespace {

std::vector<GLuint> deleted_names;  // what fake_delete was given, in order

void fake_delete(GLuint name) noexcept {
  deleted_names.push_back(name);
}

using FakeHandle = GlHandle<GLuint, fake_delete>;

int fence_objects[2];
std::vector<GLsync> deleted_fences;

void fake_delete_fence(GLsync fence) noexcept {
  deleted_fences.push_back(fence);
}

using FakeFence = GlHandle<GLsync, fake_delete_fence>;

GLsync fake_fence(int i) {
  return reinterpret_cast<GLsync>(&fence_objects[i]);
}

static_assert(!std::is_copy_constructible_v<FakeHandle> && !std::is_copy_assignable_v<FakeHandle>);
static_assert(std::is_nothrow_move_constructible_v<FakeHandle> &&
              std::is_nothrow_move_assignable_v<FakeHandle>);
static_assert(sizeof(GlBuffer) == sizeof(GLuint) && sizeof(GlFence) == sizeof(GLsync),
              "a handle is its name and nothing more");

class GlHandleTest : public ::testing::Test {
 protected:
  void SetUp() override {
    deleted_names.clear();
    deleted_fences.clear();
  }
};

TEST_F(GlHandleTest, AnEmptyHandleDeletesNothing) {
  {
    FakeHandle empty;
    EXPECT_FALSE(empty);
    EXPECT_EQ(empty.get(), 0u);
    FakeHandle zero(0);
    zero.reset();
  }
  EXPECT_TRUE(deleted_names.empty());
}

TEST_F(GlHandleTest, DeletesItsObjectOnceWhenDestroyed) {
  {
    FakeHandle handle(7);
    EXPECT_TRUE(handle);
    EXPECT_EQ(handle.get(), 7u);
    EXPECT_TRUE(deleted_names.empty());
  }
  EXPECT_EQ(deleted_names, std::vector<GLuint>{7});
}

TEST_F(GlHandleTest, MovingHandsTheObjectOverWithoutDeletingIt) {
  {
    FakeHandle from(5);
    FakeHandle to(std::move(from));
    EXPECT_EQ(from.get(), 0u);  // the moved-from handle is empty
    EXPECT_EQ(to.get(), 5u);
    EXPECT_TRUE(deleted_names.empty());
  }
  EXPECT_EQ(deleted_names, std::vector<GLuint>{5});
}

TEST_F(GlHandleTest, MoveAssignmentDeletesTheObjectAssignedOver) {
  {
    FakeHandle first(1), second(2);
    second = std::move(first);
    EXPECT_EQ(deleted_names, std::vector<GLuint>{2});
    EXPECT_EQ(second.get(), 1u);
    EXPECT_EQ(first.get(), 0u);
  }
  EXPECT_EQ(deleted_names, (std::vector<GLuint>{2, 1}));
}

TEST_F(GlHandleTest, SelfMoveKeepsTheObject) {
  {
    FakeHandle handle(3);
    FakeHandle& same = handle;
    handle = std::move(same);
    EXPECT_EQ(handle.get(), 3u);
    EXPECT_TRUE(deleted_names.empty());
  }
  EXPECT_EQ(deleted_names, std::vector<GLuint>{3});
}

TEST_F(GlHandleTest, ResetDeletesNowAndOnlyOnce) {
  {
    FakeHandle handle(9);
    handle.reset();
    EXPECT_FALSE(handle);
    EXPECT_EQ(deleted_names, std::vector<GLuint>{9});
    handle.reset();
  }
  EXPECT_EQ(deleted_names, std::vector<GLuint>{9});
}

TEST_F(GlHandleTest, FencesFollowTheSameRules) {
  {
    FakeFence fence(fake_fence(0));
    FakeFence later;
    EXPECT_FALSE(later);
    later = std::move(fence);
    EXPECT_TRUE(deleted_fences.empty());
    later = FakeFence(fake_fence(1));
    EXPECT_EQ(deleted_fences, std::vector<GLsync>{fake_fence(0)});
  }
  EXPECT_EQ(deleted_fences, (std::vector<GLsync>{fake_fence(0), fake_fence(1)}));
}

// Each alias deletes with the matching glDelete*: the object exists while the handle holds it
// and is gone after. (A generated name becomes an object when first bound.)
TEST(GlHandleGLTest, EachHandleDeletesItsKindOfObject) {
  EglContext context;
  const GlFunctions& gl = gl_functions();
  auto expect_deleted = [&](auto handle, auto is, const char* what) {
    const auto name = handle.get();
    EXPECT_TRUE(is(name)) << what << " was not created";
    handle.reset();
    EXPECT_FALSE(is(name)) << what << " was not deleted";
  };

  GlBuffer buffer = gl_generate<GlBuffer>(gl.GenBuffers);
  gl.BindBuffer(GL_ARRAY_BUFFER, buffer.get());
  gl.BindBuffer(GL_ARRAY_BUFFER, 0);
  expect_deleted(std::move(buffer), gl.IsBuffer, "buffer");

  GlVertexArray vertex_array = gl_generate<GlVertexArray>(gl.GenVertexArrays);
  gl.BindVertexArray(vertex_array.get());
  gl.BindVertexArray(0);
  expect_deleted(std::move(vertex_array), gl.IsVertexArray, "vertex array");

  GlFramebuffer framebuffer = gl_generate<GlFramebuffer>(gl.GenFramebuffers);
  gl.BindFramebuffer(GL_FRAMEBUFFER, framebuffer.get());
  gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
  expect_deleted(std::move(framebuffer), gl.IsFramebuffer, "framebuffer");

  GlRenderbuffer renderbuffer = gl_generate<GlRenderbuffer>(gl.GenRenderbuffers);
  gl.BindRenderbuffer(GL_RENDERBUFFER, renderbuffer.get());
  gl.BindRenderbuffer(GL_RENDERBUFFER, 0);
  expect_deleted(std::move(renderbuffer), gl.IsRenderbuffer, "renderbuffer");

  GlTexture texture = gl_generate<GlTexture>(gl.GenTextures);
  gl.BindTexture(GL_TEXTURE_2D, texture.get());
  gl.BindTexture(GL_TEXTURE_2D, 0);
  expect_deleted(std::move(texture), gl.IsTexture, "texture");

  expect_deleted(GlShader(gl.CreateShader(GL_VERTEX_SHADER)), gl.IsShader, "shader");
  expect_deleted(GlProgramObject(gl.CreateProgram()), gl.IsProgram, "program");

  GlFence fence(gl.FenceSync(GL_SYNC_GPU_COMMANDS_COMPLETE, 0));
  gl.Finish();  // signalled, so nothing but the handle holds it
  expect_deleted(std::move(fence), gl.IsSync, "fence");
  check_gl(gl, "the handles' objects");
}

}  // namespace
}  // namespace floc
