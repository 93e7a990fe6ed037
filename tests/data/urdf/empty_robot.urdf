<!-- BROKEN (on purpose): the robot has no links (and no joints). -->
<robot name="empty_robot">
</robot>
