<!-- Mitsuba 3: <default>/$name, <include>, id/<ref>, the transform steps, a perspective
     sensor with fov_axis x, hdrfilm with a box filter, sample_count, the path integrator,
     rectangle/cube/sphere/disk/cylinder, diffuse and twosided, area and point emitters.
     m_basic.toml is the lancer scene it means (tests/import_constructs.rs). -->
<scene version="3.0.0">
    <default name="spp" value="4"/>
    <default name="res" value="16"/>
    <default name="grey" value="0.7"/>
    <integrator type="path">
        <integer name="max_depth" value="6"/>
        <integer name="rr_depth" value="3"/>
    </integrator>
    <sensor type="perspective">
        <float name="fov" value="45"/>
        <string name="fov_axis" value="x"/>
        <transform name="to_world">
            <lookat origin="0, 1, 6" target="0, 0, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="$res"/>
            <integer name="height" value="${res}"/>
            <rfilter type="box"/>
        </film>
    </sensor>
    <include filename="m_parts.xml"/>
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="3"/>
            <rotate x="1" angle="-90"/>
            <translate y="-1"/>
        </transform>
        <ref id="white"/>
    </shape>
    <shape type="cube">
        <transform name="to_world">
            <scale x="0.3" y="0.5" z="0.3"/>
            <rotate y="1" angle="30"/>
            <translate x="-1.2" y="-0.5"/>
        </transform>
        <ref id="red"/>
    </shape>
    <shape type="sphere">
        <point name="center" x="1" y="-0.5" z="0.2"/>
        <float name="radius" value="0.5"/>
        <ref id="white"/>
    </shape>
    <shape type="disk">
        <!-- row-major: a horizontal disk of radius 0.4 at y = 0.3, facing down -->
        <transform name="to_world">
            <matrix value="0.4 0 0 0.2  0 0 -0.4 0.3  0 0.4 0 -1.5  0 0 0 1"/>
        </transform>
        <ref id="red"/>
    </shape>
    <shape type="cylinder">
        <point name="p0" x="-0.3" y="-1" z="1"/>
        <point name="p1" x="-0.3" y="0" z="1"/>
        <float name="radius" value="0.2"/>
        <ref id="white"/>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.4"/>
            <rotate x="1" angle="90"/>
            <translate y="2"/>
        </transform>
        <emitter type="area"><rgb name="radiance" value="8, 8, 6"/></emitter>
    </shape>
    <emitter type="point">
        <point name="position" x="1" y="1" z="2"/>
        <rgb name="intensity" value="2"/>
    </emitter>
</scene>
