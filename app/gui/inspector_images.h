// The images the agent inspector shows: the selected agent's first-person view, rendered on
// a view thread in a hidden window's GL context (render/view_worker.h) and uploaded here into
// a texture, and the image that went out with an LLM exchange, read back from the mind's
// record. Thread rule: main thread, with the window's context current and the GL lock held.
#pragma once

#include <chrono>
#include <memory>
#include <mutex>

struct GLFWwindow;

namespace crowd::sim {
struct Snapshot;
}
namespace crowd::ui {
struct UiState;
}
namespace crowd::render {
class ViewWorker;
}

namespace crowd::app {

class InspectorImages {
public:
    /// Makes the view thread's hidden window and starts the thread (a message in `ui` when
    /// there is no second context); `window`'s context is current again afterwards.
    InspectorImages(GLFWwindow* window, std::mutex& glLock, ui::UiState& ui);
    /// Stops the view thread, destroys its window and the textures.
    ~InspectorImages();
    InspectorImages(const InspectorImages&) = delete;
    InspectorImages& operator=(const InspectorImages&) = delete;

    /// Asks for the selected agent's view (8 times a second, at `now`), uploads one that is
    /// done, and loads the exchange image the inspector asks for.
    void update(const std::shared_ptr<const sim::Snapshot>& snap, std::chrono::steady_clock::time_point now,
                ui::UiState& ui);

private:
    void updateView(const std::shared_ptr<const sim::Snapshot>& snap, std::chrono::steady_clock::time_point now,
                    ui::UiState& ui);
    void loadSentImage(ui::UiState& ui);

    GLFWwindow* mContext = nullptr;
    std::unique_ptr<render::ViewWorker> mViews;
    unsigned mViewTex = 0;
    int mViewTexW = 0, mViewTexH = 0; // its allocated size [px]
    unsigned mSentTex = 0;            // the image of the LLM exchange the inspector shows
    std::chrono::steady_clock::time_point mLastRequest{};
};

} // namespace crowd::app
