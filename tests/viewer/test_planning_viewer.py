import numpy as np

from hpp_irrt import RRTConnect
from hpp_irrt.viewer import PlanningViewer, close_server, shared_visualizer


def test_tree_chunks_are_appended_not_resent(hole):
    planner = RRTConnect(hole, seed=0)
    planner.start_solve()
    viewer = PlanningViewer(hole)
    try:
        tree = planner.trees[0]
        sent = []
        for _ in range(4):
            planner.step()
            sent.append(viewer.update_tree(tree))
        assert sum(sent) == len(tree) - 1
        assert viewer.update_tree(tree) == 0  # nothing new, nothing sent
        assert len(viewer._tree_chunks["tree"]) == sum(1 for n in sent if n)
        viewer.show_tree(tree, color_by="collisions")
        viewer.show_arrow("fa", np.zeros(3), np.array([0.2, 0.0, 0.1]), 0xFF0000)
        viewer.show_user_path(
            np.array([hole.q_start, hole.q_goal, hole.q_start]), np.array([False, True, False])
        )
        html = viewer.static_html()
        assert "<html" in html.lower() and len(html) > 50_000
    finally:
        close_server()


def test_one_server_per_process_killed_on_close():
    a = shared_visualizer()
    b = shared_visualizer()
    assert a is b
    proc = a.window.server_proc
    assert proc.poll() is None
    close_server()
    assert proc.poll() is not None
