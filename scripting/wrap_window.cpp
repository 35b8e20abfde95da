// Module xg.window: a desktop window for interactive views (OpenCV highgui). Needs a display
// ($DISPLAY, e.g. Xvfb for tests); xg.window.available() says whether one can be opened.
#include <opencv2/highgui.hpp>

#include <cstdlib>
#include <set>
#include <string>

#include "scripting/modules.h"
#include "scripting/runtime.h"
#include "scripting/wrap_Image.h"

namespace xg::lua {

namespace {

std::set<std::string>& open_windows() {
  static std::set<std::string> names;
  return names;
}

bool have_display() {
  const char* d = std::getenv("DISPLAY");
  const char* w = std::getenv("WAYLAND_DISPLAY");
  return (d && *d) || (w && *w);
}

// xg.window.available() -> boolean: a display to open windows on ($DISPLAY or $WAYLAND_DISPLAY)
int w_window_available(lua_State* L) {
  lua_pushboolean(L, have_display());
  return 1;
}

// xg.window.show(title, image): shows `image` (8-bit BGR or grey) in the window `title`, opened
// at the image's size on first use. Error when there is no display or the image is empty.
int w_window_show(lua_State* L) {
  std::string title = check_string_arg(L, 1);
  const cv::Mat& img = check_type<cv::Mat>(L, 2, kImageType);
  if (!have_display())
    return raise_error(L, "xg.window.show: no display ($DISPLAY is not set; run under X or Xvfb)");
  if (img.empty()) return raise_error(L, "xg.window.show: the image is empty (0 x 0)");
  catch_except(L, [&] {
    if (!open_windows().count(title)) {
      cv::namedWindow(title, cv::WINDOW_AUTOSIZE | cv::WINDOW_GUI_NORMAL);
      open_windows().insert(title);
    }
    cv::imshow(title, img);
    return 0;
  });
  return 0;
}

// xg.window.wait_key([ms = 0]) -> key (string of one character, or "left"/"right"/"up"/"down",
// "escape", "enter", "backspace", or "code:N"), or nil after `ms` milliseconds without a key
// (0 waits for ever). Also nil when every window was closed by the user.
int w_window_wait_key(lua_State* L) {
  const int ms = opt_int_arg(L, 1, 0, "xg.window.wait_key", "ms", 0);
  int key = -1;
  catch_except(L, [&] {
    if (ms == 0) {
      // Wait in slices so that a window closed by the user ends the wait.
      for (;;) {
        key = cv::waitKeyEx(100);
        if (key >= 0) break;
        bool any = false;
        for (const auto& t : open_windows())
          any = any || cv::getWindowProperty(t, cv::WND_PROP_VISIBLE) > 0;
        if (!any) break;
      }
    } else {
      key = cv::waitKeyEx(ms);
    }
    return 0;
  });
  if (key < 0) {
    lua_pushnil(L);
    return 1;
  }
  const int low = key & 0xFFFF;
  const char* name = nullptr;
  switch (low) {
    case 27:
      name = "escape";
      break;
    case 13:
    case 10:
    case 0xFF0D:
      name = "enter";
      break;
    case 8:
    case 0xFF08:
      name = "backspace";
      break;
    case 0xFF51:
      name = "left";
      break;
    case 0xFF52:
      name = "up";
      break;
    case 0xFF53:
      name = "right";
      break;
    case 0xFF54:
      name = "down";
      break;
    default:
      break;
  }
  // Qt reports arrows as 0x10000xx; map those too.
  switch (key) {
    case 0x1000012:
      name = "left";
      break;
    case 0x1000013:
      name = "up";
      break;
    case 0x1000014:
      name = "right";
      break;
    case 0x1000015:
      name = "down";
      break;
    case 0x1000000:
      name = "escape";
      break;
    case 0x1000004:
    case 0x1000005:
      name = "enter";
      break;
    default:
      break;
  }
  if (name) {
    lua_pushstring(L, name);
  } else if (low >= 32 && low < 127) {
    const char c = char(low);
    lua_pushlstring(L, &c, 1);
  } else {
    lua_pushfstring(L, "code:%d", key);
  }
  return 1;
}

// xg.window.close([title]): closes one window, or all when no title is given.
int w_window_close(lua_State* L) {
  if (!have_display()) return 0;
  catch_except(L, [&] {
    if (lua_isnoneornil(L, 1)) {
      cv::destroyAllWindows();
      open_windows().clear();
    } else {
      std::string title = lua_tostring(L, 1);
      if (open_windows().erase(title)) cv::destroyWindow(title);
    }
    cv::waitKey(1);  // lets the GUI process the close
    return 0;
  });
  return 0;
}

const Function functions[] = {
    {"available", w_window_available,
     "xg.window.available() -> boolean\n"
     "Whether a display is there to open windows on ($DISPLAY or $WAYLAND_DISPLAY)."},
    {"show", w_window_show,
     "xg.window.show(title, image)\n"
     "Shows the image in the window `title` (opened at the image's size on first use). Error "
     "without a display or for an empty image."},
    {"wait_key", w_window_wait_key,
     "xg.window.wait_key([ms = 0]) -> key | nil\n"
     "The next key pressed in a window: one character, or \"left\", \"right\", \"up\", \"down\", "
     "\"escape\", \"enter\", \"backspace\", \"code:N\"; nil after ms milliseconds without a key "
     "(0 waits for ever) or when every window was closed."},
    {"close", w_window_close,
     "xg.window.close([title])\n"
     "Closes the window, or all of them."},
    {nullptr, nullptr, nullptr}};

}  // namespace

void open_window(lua_State* L) {
  register_module(L, "window", functions, "Desktop windows for interactive views (xgrasp view).");
}

}  // namespace xg::lua
